"""The one-shot example: which problem PlanBench shows solved, and its plan.

PlanBench's one-shot prompt for ``instance-N`` shows ``instance-(N-1)`` of the same folder with
the plan Fast Downward's A* with LM-cut found for it. Where ties make several optimal plans,
the prompt is reproduced only with PlanBench's own plan, so a plans file is read first:
PlanBench's ``optimal_plans_<folder>.json`` (file name -> {"plan": "(a x)\\n(b y)"}) or a
PlanBench results file (its rows' ``ground_truth_plan``). Without one, Fast Downward is run.
"""

from __future__ import annotations

import json
import re
import threading
from pathlib import Path

from qplan.core.actions import to_ipc
from qplan.core.errors import InputFileError
from qplan.core.fastdownward import run_fd

_INSTANCE = re.compile(r"^instance-(\d+)\.pddl$")
_plans: dict[str, dict[str, list[str]]] = {}
_solved: dict[tuple[str, str], list[str]] = {}
_lock = threading.Lock()


def previous_instance(problem: Path) -> Path | None:
    """``instance-(N-1).pddl`` beside ``instance-N.pddl``, as PlanBench picks; None if there is none."""
    match = _INSTANCE.match(problem.name)
    if not match:
        return None
    candidate = problem.with_name(f"instance-{int(match.group(1)) - 1}.pddl")
    return candidate if candidate.is_file() else None


def default_plans_file(problem: Path) -> Path | None:
    """PlanBench's ``optimal_plans_<folder>.json`` beside the problem's folder, when there."""
    candidate = problem.parent.parent / f"optimal_plans_{problem.parent.name}.json"
    return candidate if candidate.is_file() else None


def _read_plans(path: Path) -> dict[str, list[str]]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise InputFileError(f"cannot read example plans {path}: {type(exc).__name__}") from None
    table: dict[str, list[str]] = {}
    if isinstance(data, dict) and isinstance(data.get("instances"), list):  # a PlanBench results file
        for row in data["instances"]:
            plan = row.get("ground_truth_plan") if isinstance(row, dict) else None
            if isinstance(plan, list) and "instance_id" in row:
                table[f"instance-{row['instance_id']}.pddl"] = [str(a) for a in plan]
    elif isinstance(data, dict):
        for name, entry in data.items():
            plan = entry.get("plan") if isinstance(entry, dict) else None
            if isinstance(plan, str):
                table[name] = [line.strip() for line in plan.splitlines() if line.strip()]
    if not table:
        raise InputFileError(f"{path} holds no example plans (PlanBench's optimal plans or results file)")
    return table


def plans_in(path: Path) -> dict[str, list[str]]:
    key = str(path)
    with _lock:
        if key not in _plans:
            _plans[key] = _read_plans(path)
        return _plans[key]


def example_plan(example: Path, domain: Path, plans_file: Path | None) -> tuple[list[str], str]:
    """The example's plan as PDDL lines, and where it came from."""
    for source in (plans_file, default_plans_file(example)):
        if source is not None and example.name in plans_in(source):
            return plans_in(source)[example.name], str(source)
    key = (str(example), str(domain))
    with _lock:
        cached = _solved.get(key)
    if cached is None:
        result = run_fd(domain, example, "astar", "lmcut", timeout_s=60)
        cached = [to_ipc(a) for a in result.plan]
        with _lock:
            _solved[key] = cached
    return cached, "Fast Downward A* with LM-cut"
