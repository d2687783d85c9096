"""Writing output files whole or not at all.

A report, a figure or a graph is written to a temporary file beside its target and renamed
over it, so a full disk or an interrupted command leaves the old file (or none), never a
0-byte or half-written one; the temporary file is removed on failure. A failed write is one
line naming the file (a full disk is the user's to fix, so it is a usage error).
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path

from qplan.core.errors import UsageError


class OutputError(UsageError):
    """An output file cannot be written (full disk, read-only folder, a folder in its place)."""


def cannot_write(path: Path, exc: OSError) -> OutputError:
    return OutputError(f"cannot write {path}: {exc.strerror or exc}")


@contextlib.contextmanager
def atomic_target(path: str | Path) -> Iterator[Path]:
    """A temporary path to write ``path``'s content to (same folder, same suffix); renamed over
    ``path`` when the block ends without error, removed otherwise."""
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.tmp-{os.getpid()}{path.suffix}")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        yield tmp
        os.replace(tmp, path)
    except OSError as exc:
        raise cannot_write(path, exc) from None
    finally:
        with contextlib.suppress(OSError):
            tmp.unlink()


def write_atomic(path: str | Path, data: str | bytes) -> None:
    with atomic_target(path) as tmp:
        if isinstance(data, bytes):
            tmp.write_bytes(data)
        else:
            tmp.write_text(data, encoding="utf-8")


def check_folder(path: Path, option: str) -> None:
    """A usage error now when ``path`` cannot be an output folder (a file is in its way)."""
    existing = path
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if existing.exists() and not existing.is_dir():
        raise OutputError(f"{option} {path}: {existing} is a file; name a folder")


def check_file(path: Path, option: str) -> None:
    """A usage error now when ``path`` cannot be an output file (a folder is in its way)."""
    if path.is_dir():
        raise OutputError(f"{option} {path} is a folder; name a file")
    check_folder(path.parent, option)
