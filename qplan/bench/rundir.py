"""The run folder: usable as one, and held by one bench at a time.

Two benches appending to one ``results.jsonl`` would run everything twice. A bench holds an
exclusive ``flock`` on ``RUN_DIR/.lock`` while it runs; the kernel drops the lock when the
process ends in any way (``kill -9`` included), so a stale lock never blocks a resume.
"""

from __future__ import annotations

import errno
import fcntl
import os
from pathlib import Path

from qplan.core.errors import InputFileError, UsageError

LOCK_NAME = ".lock"


def out_error(out: Path, exc: OSError) -> InputFileError:
    """An OS error on the run folder, as one line the user can act on."""
    reason = exc.strerror or type(exc).__name__
    if exc.errno == errno.ENOSPC:
        return InputFileError(f"cannot write to {out}: no space left on the device; free some space and rerun "
                              "the same command to resume")
    if exc.errno in (errno.EROFS, errno.EACCES, errno.EPERM):
        return InputFileError(f"cannot write to {out}: {reason}; choose a writable --out")
    return InputFileError(f"cannot use {out} as a run folder: {reason}")


def prepare(out: Path) -> None:
    """Create the run folder and its traces/ folder, or say why that is impossible."""
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out} is a file, not a folder; name a folder for the run")
    try:
        out.mkdir(parents=True, exist_ok=True)
        (out / "traces").mkdir(exist_ok=True)
    except OSError as exc:
        raise out_error(out, exc) from None


class RunDirLock:
    """``with RunDirLock(out):`` — refuses when another process holds the folder."""

    def __init__(self, out: Path):
        self.path = Path(out) / LOCK_NAME
        self._fd: int | None = None

    def __enter__(self) -> RunDirLock:
        try:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            raise out_error(self.path.parent, exc) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = _read_pid(fd)
            os.close(fd)
            who = f" (process {holder})" if holder else ""
            raise UsageError(f"{self.path.parent} is in use by another qplan bench{who}; wait for it to end "
                             "or use another --out") from None
        os.set_inheritable(fd, False)
        try:
            os.ftruncate(fd, 0)
            os.write(fd, f"{os.getpid()}\n".encode())
        except OSError:
            pass  # the pid is only a hint for the message above
        self._fd = fd
        return self

    def __exit__(self, *exc_info) -> None:
        if self._fd is not None:
            fcntl.flock(self._fd, fcntl.LOCK_UN)
            os.close(self._fd)
            self._fd = None


def _read_pid(fd: int) -> str:
    try:
        os.lseek(fd, 0, os.SEEK_SET)
        text = os.read(fd, 32).decode(errors="replace").strip()
    except OSError:
        return ""
    return text if text.isdigit() else ""
