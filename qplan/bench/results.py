"""``results.jsonl``: one run result per line, appended and flushed as each run ends.

A process killed mid-write can leave a partial last line. Reading skips it; before appending,
the file is cut back to its last complete line, so it never breaks a later read. A last line
that is a whole result short of its newline is kept: the newline is added instead.
"""

from __future__ import annotations

import json
import os
import re
import threading
from collections.abc import Iterator
from pathlib import Path

from pydantic import ValidationError

from qplan.bench.keys import latest_per_run
from qplan.core.errors import InputFileError, UsageError
from qplan.core.records import RunResult
from qplan.llm.secrets import redact


def iter_results(path: Path) -> Iterator[RunResult]:
    """Stream results without holding the file in memory; a damaged line is skipped only at
    the end of the file (an interrupted write) and is an error anywhere else."""
    pending: tuple[int, str] | None = None
    with path.open("r", encoding="utf-8", errors="replace") as handle:
        for number, line in enumerate(handle, start=1):
            if pending is not None:
                raise InputFileError(f"{path}:{pending[0]}: damaged result line ({pending[1]})")
            if not line.strip():
                continue
            try:
                yield RunResult.model_validate_json(line)
            except (ValidationError, ValueError) as exc:
                if line.endswith("\n"):
                    raise InputFileError(f"{path}:{number}: not a run result ({_short(exc)})") from None
                pending = (number, _short(exc))


def _short(exc: Exception) -> str:
    return str(exc).splitlines()[0][:120]


class ResultsFile:
    """Appends results safely from many threads."""

    def __init__(self, path: Path):
        self.path = path
        self._lock = threading.Lock()

    def repair(self) -> int:
        """Cut a partial last line left by a killed process; returns the bytes removed."""
        if not self.path.is_file():
            return 0
        with self.path.open("rb+") as handle:
            handle.seek(0, os.SEEK_END)
            size = handle.tell()
            if size == 0:
                return 0
            handle.seek(max(0, size - 1))
            if handle.read(1) == b"\n":
                return 0
            data_end = _last_newline(handle, size)
            handle.seek(data_end)
            tail = handle.read(size - data_end)
            if _is_result(tail):
                handle.seek(size)
                handle.write(b"\n")
                return 0
            handle.truncate(data_end)
            return size - data_end

    def append(self, result: RunResult) -> None:
        line = redact(result.model_dump_json()) + "\n"
        with self._lock, self.path.open("a", encoding="utf-8") as handle:
            handle.write(line)
            handle.flush()
            os.fsync(handle.fileno())


def _is_result(data: bytes) -> bool:
    try:
        RunResult.model_validate_json(data)
    except (ValidationError, ValueError):
        return False
    return True


def _last_newline(handle, size: int) -> int:
    """Offset just after the last newline (0 when there is none)."""
    block = 65536
    position = size
    while position > 0:
        start = max(0, position - block)
        handle.seek(start)
        chunk = handle.read(position - start)
        index = chunk.rfind(b"\n")
        if index >= 0:
            return start + index + 1
        position = start
    return 0


def write_json_atomic(path: Path, data: dict | str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(redact(data if isinstance(data, str) else json.dumps(data, indent=1) + "\n"))
    tmp.replace(path)


def load_results(run_dirs: list[str | Path]) -> list[RunResult]:
    """The results of run folders (or results files), one row per run: the latest."""
    out: list[RunResult] = []
    for run_dir in run_dirs:
        path = Path(run_dir)
        path = path / "results.jsonl" if path.is_dir() else path
        if not path.is_file():
            raise UsageError(f"no results.jsonl in {run_dir}")
        for result in iter_results(path):
            _check_names(result, path)
            out.append(result)
    return latest_per_run(out)


_CONTROL = re.compile(r"[\x00-\x1f\x7f-\x9f]")


def _check_names(result: RunResult, path: Path) -> None:
    """A row whose names hold control characters was edited or damaged: they would end up in
    file names, figures and terminals, so the report refuses the file."""
    for name in ("domain", "planner", "model", "problem", "trace_file"):
        value = getattr(result, name)
        if isinstance(value, str) and _CONTROL.search(value):
            shown = _CONTROL.sub(lambda m: f"\\x{ord(m.group()):02x}", value)[:80]
            raise UsageError(f"{path}: a row's {name} holds control characters ({shown}); "
                             "the file was edited or damaged")


