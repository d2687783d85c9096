"""Rows of a results file that did not come from the bench of their folder.

A bench writes each run's trace into its folder before the run's row, and every problem it
runs lies under the problem paths of its command (run.json). A row whose trace is missing or
belongs to another run, or whose problem lies outside those paths, was copied in from another
bench (or the folder was edited); the report counts it but says so.
"""

from __future__ import annotations

import re
from pathlib import Path

from qplan.bench.report.graph_pages import inside
from qplan.core.records import RunResult

_RUN_ID = re.compile(r'"run_id"\s*:\s*"([^"]*)"')


def strangers(folder: Path, rows: list[RunResult], manifest: dict | None) -> list[tuple[RunResult, str]]:
    """Each row of ``folder``'s results that looks pasted in, with why."""
    roots = [Path(p) for p in (manifest or {}).get("problems") or [] if isinstance(p, str)]
    out = []
    for row in rows:
        why = _trace_problem(folder, row)
        if not why and roots and not any(_under(Path(row.problem_path or row.problem), root) for root in roots):
            why = "its problem is not under the bench's problem paths " + ", ".join(map(str, roots))
        if why:
            out.append((row, why))
    return out


def _trace_problem(folder: Path, row: RunResult) -> str | None:
    if not row.trace_file:
        return None  # rows written before traces were named; nothing to check against
    if not inside(folder, row.trace_file) or not (folder / row.trace_file).is_file():
        return f"its trace {row.trace_file} is not in the folder"
    try:
        with (folder / row.trace_file).open(encoding="utf-8", errors="replace") as handle:
            head = handle.read(4096)
    except OSError:
        return None
    found = _RUN_ID.search(head)
    if found and row.run_id and found.group(1) != row.run_id:
        return f"its trace {row.trace_file} is of another run"
    return None


def _under(path: Path, root: Path) -> bool:
    if path == root:
        return True
    try:
        return path.is_relative_to(root) or path.resolve().is_relative_to(root.resolve())
    except (OSError, ValueError):
        return False
