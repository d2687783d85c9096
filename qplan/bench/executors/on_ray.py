"""Runs as Ray tasks, on a cluster (``--ray-address``) or a Ray started for the bench.

The Ray driver session (``ray_session.RaySession``) runs in a child process, so nothing Ray
does to its own process -- an abort in its C++ core, a head that goes away -- can take the
bench with it: the bench sees the child end, records the runs in flight as infrastructure
errors (retried on resume) and says so in one line. The child connects before the bench
writes anything, within ``--ray-connect-timeout`` seconds.

A process already connected to Ray (qplan used as a library after ``ray.init``) keeps its
connection: the session then runs in this process, on that connection.
"""

from __future__ import annotations

import json
import os
import queue
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import asdict
from pathlib import Path

from qplan.bench.executors.base import Finished
from qplan.bench.job import Job
from qplan.bench.plan import BenchConfig, RunSpec
from qplan.core.errors import InfrastructureError, UsageError

STOP_GRACE_S = 20.0  # how long a session may take to disconnect before its processes are killed
# A child still inside ray.init holds no connection to end, and Ray's connect loop runs in C++,
# where SIGTERM's handler never gets a turn: it is given this long, then killed.
CONNECTING_GRACE_S = 2.0


def check_reachable(address: str, timeout_s: float = 5.0) -> None:
    """Refuse at once an address where nothing listens: Ray itself would wait for it forever."""
    if address == "auto" or "://" in address and not address.startswith("ray://"):
        return
    host, _, port = address.removeprefix("ray://").rpartition(":")
    if not host or not port.isdigit():
        raise UsageError(f"--ray-address {address!r} is not auto, HOST:PORT or ray://HOST:PORT")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=timeout_s).close()
    except OSError as exc:
        raise UsageError(f"no Ray cluster answers at {address} ({exc.strerror or exc}); start one with "
                         "'ray start --head' or fix --ray-address") from None


def _connected_here() -> bool:
    ray = sys.modules.get("ray")
    return ray is not None and ray.is_initialized()


class RayExecutor:
    name = "ray"

    def __init__(self, config: BenchConfig, needs_store: bool):
        from qplan.bench.executors.base import limits_of
        from qplan.bench.executors.ray_session import Settings
        from qplan.llm.paths import store_path

        self.config = config
        self.capacity = 0
        self.lost: str | None = None
        self.settings = Settings(address=config.ray_address, runtime_env=config.ray_runtime_env, jobs=config.jobs,
                                 retries=config.retries, limits=asdict(limits_of(config)), needs_store=needs_store,
                                 store_path=str(store_path().resolve()))
        self._specs: dict[int, tuple[RunSpec, float]] = {}
        self._next = 0
        self._session = None  # in-process session, when this process is connected already
        self._child: subprocess.Popen | None = None
        self._ready = False  # the child said it is connected
        self._events: queue.Queue = queue.Queue()
        self._log: Path | None = None

    @property
    def where(self) -> str:
        return f"the Ray cluster at {self.config.ray_address}" if self.config.ray_address else "the local Ray instance"

    # -- starting -----------------------------------------------------------------------------

    def start(self) -> None:
        if _connected_here():
            from qplan.bench.executors.ray_session import RaySession

            self._session = RaySession(self.settings)
            self.capacity = self._session.start()
            return
        from qplan.bench.executors.ray_session import require_ray

        require_ray()  # a missing Ray is a one-line error here, not a dead child
        self._spawn()
        timeout = self.config.ray_connect_timeout_s
        try:
            event = self._events.get(timeout=timeout)
        except queue.Empty:
            self._stop_child()
            raise InfrastructureError(f"cannot connect to {self.where}: no answer within {timeout:g} s "
                                      "(is it a Ray cluster? see --ray-connect-timeout)") from None
        if "ready" in event:
            self._ready = True
            self.capacity = int(event["ready"])
            return
        why = event.get("error") or self._why_ended(event)
        self._stop_child(STOP_GRACE_S)  # it is ending by itself, after saying why
        if "error" in event:
            raise UsageError(why)
        raise InfrastructureError(f"cannot start a Ray session for the bench: {why}")

    def _spawn(self) -> None:
        fd, name = tempfile.mkstemp(prefix="qplan-ray-", suffix=".log")
        self._log = Path(name)
        read_end, write_end = os.pipe()
        try:
            self._child = subprocess.Popen(
                [sys.executable, "-m", "qplan.bench.executors.ray_session", str(write_end)],
                stdin=subprocess.PIPE, stdout=fd, stderr=fd, pass_fds=(write_end,), start_new_session=True,
                text=True, encoding="utf-8")
        finally:
            os.close(write_end)
            os.close(fd)
        threading.Thread(target=self._read, args=(read_end,), daemon=True).start()
        self._send({"op": "start", **asdict(self.settings)})

    def _read(self, fd: int) -> None:
        with os.fdopen(fd, "r", encoding="utf-8") as events:
            for line in events:
                try:
                    self._events.put(json.loads(line))
                except ValueError:
                    continue
        self._events.put({"ended": True})

    def _send(self, command: dict) -> None:
        try:
            self._child.stdin.write(json.dumps(command) + "\n")
            self._child.stdin.flush()
        except (BrokenPipeError, OSError, ValueError):
            pass  # the child is gone; its end reaches wait() through the events

    # -- the interface ------------------------------------------------------------------------

    def submit(self, job: Job) -> None:
        job_id = self._next
        self._next += 1
        self._specs[job_id] = (job.spec, time.time())
        data = {**job.to_json(), "threaded": job.spec.threaded}
        if self._session is not None:
            self._session.submit(job_id, data)
        else:
            self._send({"op": "submit", "id": job_id, "job": data})

    def wait(self, timeout: float) -> list[Finished]:
        if self._session is not None:
            events = [{"done": i, "payload": p, "received": time.time()} if e is None else {"lost": i, "error": e}
                      for i, p, e in self._session.wait(timeout)]
        else:
            events = self._drain(timeout)
        out = []
        for event in events:
            if "done" in event:
                spec, submitted = self._specs.pop(event["done"])
                out.append(Finished(spec, event["payload"], submitted=submitted, received=event.get("received")))
            elif "lost" in event:
                spec, submitted = self._specs.pop(event["lost"])
                out.append(Finished(spec, error=event["error"], attempts=self.config.retries + 1, submitted=submitted))
            else:  # the session itself is gone: every run in flight with it
                self.lost = self._why_ended(event)
                out += [Finished(spec, error=f"lost with the Ray session: {self.lost}", submitted=submitted)
                        for spec, submitted in self._specs.values()]
                self._specs.clear()
        return out

    def _drain(self, timeout: float) -> list[dict]:
        if self.lost is not None:
            return []
        try:
            events = [self._events.get(timeout=timeout)]
        except queue.Empty:
            return []
        while True:
            try:
                events.append(self._events.get_nowait())
            except queue.Empty:
                return events

    def _why_ended(self, event: dict) -> str:
        if "fatal" in event:
            return event["fatal"]
        code = self._child.wait(timeout=30) if self._child is not None else None
        last = _last_line(self._log) if self._log else ""
        how = f"exited with code {code}" if code is not None and code >= 0 else f"was killed by signal {-(code or 0)}"
        return f"the Ray driver process {how}" + (f" ({last})" if last else "") + f"; Ray's log: {self._log}"

    def cancel(self) -> None:
        """Discard the runs in flight: end the session (never ``ray.cancel``; see ray_session)."""
        self._specs.clear()
        if self._child is not None and self._child.poll() is None:
            self._child.send_signal(signal.SIGTERM)
        self.close()

    def close(self) -> None:
        if self._session is not None:
            self._session.close()
            self._session = None
        if self._child is not None:
            self._stop_child()
            if self.lost is None and self._log is not None:
                self._log.unlink(missing_ok=True)

    def _stop_child(self, grace_s: float | None = None) -> None:
        """``grace_s``: how long the session may take to disconnect on its own; by default
        STOP_GRACE_S once it is connected, none while it is still connecting (nothing to end)."""
        child, self._child = self._child, None
        if child is None:
            return
        if grace_s is None:
            grace_s = STOP_GRACE_S if self._ready else 0
        try:
            child.stdin.close()  # end of input: the session disconnects and exits
        except OSError:
            pass
        if grace_s:
            try:
                child.wait(timeout=grace_s)
            except subprocess.TimeoutExpired:
                pass
        if child.poll() is None:
            child.send_signal(signal.SIGTERM)
            try:
                child.wait(timeout=5 if grace_s else CONNECTING_GRACE_S)
            except subprocess.TimeoutExpired:
                pass
        try:
            os.killpg(child.pid, signal.SIGKILL)  # whatever the session left in its own process group
        except (ProcessLookupError, PermissionError):
            pass


def _last_line(path: Path) -> str:
    """The last line of Ray's log that says something (its C++ aborts end with a check message)."""
    try:
        lines = [line.strip() for line in path.read_text(errors="replace").splitlines() if line.strip()]
    except OSError:
        return ""
    for line in reversed(lines):
        if "Check failed" in line or "Error" in line or "error" in line:
            return line[:300]
    return lines[-1][:300] if lines else ""
