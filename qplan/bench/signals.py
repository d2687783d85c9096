"""Signals in a bench: SIGTERM stops it like Ctrl-C, and workers never outlive it.

The main process turns SIGTERM into KeyboardInterrupt, so the same path runs (finished runs
kept, the session marked ended) and the command exits 128 + 15. Worker processes ignore
Ctrl-C (the main process decides), kill their Fast Downward children and exit on SIGTERM,
and exit on their own when the bench process disappears (``kill -9``).
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading

from qplan.core.children import kill_all, watch_parent

_received: list[int] = []


def last_signal() -> int | None:
    """The signal that stopped the last bench in this process (None: none, or Ctrl-C)."""
    return _received[-1] if _received else None


_recording = threading.local()


@contextlib.contextmanager
def terminate_as_interrupt():
    """While inside, SIGTERM raises KeyboardInterrupt in the main thread, as Ctrl-C does --
    except inside ``recording()``, where both wait for the record to be whole."""
    _received.clear()
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def on_signal(signum, _frame):
        if signum == signal.SIGTERM:
            _received.append(signum)
        if getattr(_recording, "depth", 0):
            _recording.pending = True
            return
        raise KeyboardInterrupt

    previous = {sig: signal.signal(sig, on_signal) for sig in (signal.SIGTERM, signal.SIGINT)}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


@contextlib.contextmanager
def recording():
    """A finished run being recorded (its trace, its row, its count): Ctrl-C and SIGTERM wait
    for the end of it, so the rows in the file and the runs counted as kept are always equal."""
    _recording.depth = getattr(_recording, "depth", 0) + 1
    try:
        yield
    finally:
        _recording.depth -= 1
        if not _recording.depth and getattr(_recording, "pending", False):
            _recording.pending = False
            raise KeyboardInterrupt


def worker_init(parent_pid: int) -> None:
    """Initializer of bench worker processes."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)

    def on_term(_signum, _frame):
        kill_all()
        os._exit(128 + signal.SIGTERM)

    signal.signal(signal.SIGTERM, on_term)
    watch_parent(parent_pid)
