"""``qplan serve-world`` in a child process on a free port, stopped when the block ends."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TOKEN = "test-token-0123456789"


@dataclass
class Served:
    url: str
    process: subprocess.Popen

    @property
    def port(self) -> int:
        return int(self.url.rsplit(":", 1)[1])

    def kill(self) -> None:
        if self.process.poll() is None:
            os.killpg(self.process.pid, signal.SIGKILL)
            self.process.wait(timeout=10)


def env(token: str | None = TOKEN, **extra: str) -> dict[str, str]:
    out = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in (str(ROOT), os.environ.get("PYTHONPATH")) if p)}
    out.pop("QPLAN_WORLD_TOKEN", None)
    if token is not None:
        out["QPLAN_WORLD_TOKEN"] = token
    out.update(extra)
    return out


@contextmanager
def serving(problem: str | Path, *args: str, port: int = 0, python: str = sys.executable,
            token: str = TOKEN, extra_env: dict[str, str] | None = None) -> Iterator[Served]:
    cmd = [python, "-m", "qplan", "serve-world", str(problem), "--port", str(port), *args]
    process = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               env=env(token, **(extra_env or {})), start_new_session=True)
    served = None
    try:
        line = process.stdout.readline()
        if " at http://" not in line:
            raise RuntimeError(f"serve-world did not start: {line}{process.stderr.read()}")
        served = Served(line.split(" at ", 1)[1].split(";", 1)[0].strip(), process)
        _wait_listening(served.port)
        yield served
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGTERM)
            try:
                process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()
        process.stdout.close()
        process.stderr.close()


def _wait_listening(port: int, timeout_s: float = 30.0) -> None:
    import socket

    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            socket.create_connection(("127.0.0.1", port), timeout=1).close()
            return
        except OSError:
            time.sleep(0.05)
    raise RuntimeError(f"nothing listens on {port}")
