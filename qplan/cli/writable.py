"""Checking before a paid run that its output file can be written."""

from __future__ import annotations

import os
from pathlib import Path

from qplan.core.errors import InputFileError


def check_writable(path: Path, option: str) -> None:
    """Raise a usage error now if ``path`` could not be written later (nothing is left behind)."""
    if path.is_dir():
        raise InputFileError(f"{option} {path} is a folder; name a file")
    parent = path.parent
    existing = parent
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir():
        raise InputFileError(f"{option} {path}: {existing} is a file, not a folder")
    if path.exists():
        ok = os.access(path, os.W_OK)
    else:
        ok = os.access(existing, os.W_OK | os.X_OK)
    if ok:
        # access() says yes to root everywhere; a read-only file system still refuses.
        try:
            probe_dir = parent if parent.exists() else existing
            probe = probe_dir / f".qplan-write-test-{os.getpid()}"
            probe.write_bytes(b"")
            probe.unlink()
        except OSError as exc:
            raise InputFileError(f"cannot write {option} {path}: {exc.strerror}") from None
        return
    raise InputFileError(f"cannot write {option} {path}: permission denied")
