"""Child processes (Fast Downward) that never outlive the process that started them.

Each child runs in a session of its own, so the whole tree it spawns (the driver starts the
translator and the search) can be killed as one group: when the run ends early, when a bench
worker is told to stop, or when a worker notices that the bench itself has died.
"""

from __future__ import annotations

import os
import signal
import subprocess
import threading
import time
from collections.abc import Callable

_live: set[int] = set()
_live_lock = threading.Lock()


def kill_all() -> None:
    """Kill every child group still running (safe to call from a signal handler or thread)."""
    with _live_lock:
        groups = list(_live)
    for group in groups:
        _kill_group(group)


def _kill_group(group: int) -> None:
    try:
        os.killpg(group, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


class Stopped(Exception):
    """``on_line`` asked to stop the child; carries what it said."""


def run_child(cmd: list[str], cwd: str, timeout_s: float | None,
              on_line: Callable[[str], str | None] | None = None) -> tuple[int | None, str, str]:
    """Run ``cmd``; returns (exit code, stdout, stderr); exit code None when it ran past ``timeout_s``.

    ``on_line`` sees each stdout line as it comes; a string it returns stops the child at once
    and is raised as ``Stopped``.
    """
    proc = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    with _live_lock:
        _live.add(proc.pid)
    err_chunks: list[str] = []
    reader = threading.Thread(target=lambda: err_chunks.append(proc.stderr.read()), daemon=True)
    reader.start()
    out_lines: list[str] = []
    timer = None
    timed_out = threading.Event()
    if timeout_s is not None:
        def expire() -> None:
            timed_out.set()
            _kill_group(proc.pid)
        timer = threading.Timer(max(0.0, timeout_s), expire)
        timer.daemon = True
        timer.start()
    try:
        for line in proc.stdout:
            out_lines.append(line)
            if on_line is not None:
                reason = on_line(line)
                if reason:
                    raise Stopped(reason)
        proc.wait()
        reader.join(timeout=5)
    finally:
        if timer is not None:
            timer.cancel()
        if proc.poll() is None:
            _kill_group(proc.pid)
            proc.wait()
        else:
            _kill_group(proc.pid)  # grandchildren the driver left behind, if any
        with _live_lock:
            _live.discard(proc.pid)
        proc.stdout.close()
    code = None if timed_out.is_set() else proc.returncode
    return code, "".join(out_lines), "".join(err_chunks)


def watch_parent(parent_pid: int, interval_s: float = 0.2) -> None:
    """In a worker: exit, killing its children, as soon as ``parent_pid`` is gone."""

    def watch() -> None:
        while True:
            if os.getppid() != parent_pid:
                kill_all()
                os._exit(1)
            time.sleep(interval_s)

    threading.Thread(target=watch, name="qplan-parent-watch", daemon=True).start()
