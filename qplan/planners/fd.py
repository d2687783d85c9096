"""Running Fast Downward from the up-fast-downward wheel (prebuilt binaries, no network).

The driver writes intermediate files into its working directory, so each run gets a
temporary directory of its own.
"""

from __future__ import annotations

import re
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

from qplan.core.errors import PlannerFailure
from qplan.core.wheels import wheel_file
from qplan.domains.actions import format_action, split_action

SEARCHES = {
    "astar": "astar({h})",
    "wastar": "eager_wastar([{h}], w=3)",
    "gbfs": "eager_greedy([{h}])",
}
HEURISTICS = {"lmcut": "lmcut()", "ff": "ff()", "cg": "cg()", "blind": "blind()"}

# Exit codes of the Fast Downward driver (driver/returncodes.py).
_SOLVED = {0, 1, 2, 3}
_UNSOLVABLE = {10, 11}
_INPUT_ERRORS = {30, 31, 33, 36}
_UNSUPPORTED = 34  # the search or heuristic cannot handle the task (lmcut and conditional effects)
# Handles conditional effects and axioms, so it stands in where the chosen heuristic cannot.
FALLBACK_HEURISTIC = "ff"


@dataclass
class FDResult:
    solved: bool
    unsolvable: bool
    plan: list[str]
    expanded: int
    generated: int
    evaluated: int
    search_time_s: float | None
    search_config: str


def driver_path() -> Path:
    return wheel_file("up_fast_downward", "downward/fast-downward.py", "up-fast-downward", "Fast Downward")


def search_config(search: str, heuristic: str) -> str:
    return SEARCHES[search].format(h=HEURISTICS[heuristic])


def _count(pattern: str, text: str) -> int:
    # The last report is the final one (searches print progress lines earlier).
    found = re.findall(pattern, text)
    return int(found[-1]) if found else 0


def run_fd(domain: str | Path, problem: str | Path, search: str = "astar", heuristic: str = "lmcut",
           timeout_s: float = 300.0) -> FDResult:
    """Solve with Fast Downward; returns the plan in canonical action form and search counts."""
    config = search_config(search, heuristic)
    with tempfile.TemporaryDirectory(prefix="qplan-fd-") as work:
        plan_file = Path(work) / "plan"
        cmd = [sys.executable, str(driver_path()), "--plan-file", str(plan_file),
               str(Path(domain).resolve()), str(Path(problem).resolve()), "--search", config]
        try:
            proc = subprocess.run(cmd, cwd=work, capture_output=True, text=True, timeout=timeout_s)
        except subprocess.TimeoutExpired as exc:
            raise PlannerFailure(f"Fast Downward ran past {timeout_s:.0f} s on {problem}") from exc
        out = proc.stdout
        if proc.returncode == _UNSUPPORTED and heuristic != FALLBACK_HEURISTIC:
            # The search config actually run is in the result (and so in the trace's note).
            return run_fd(domain, problem, search, FALLBACK_HEURISTIC, timeout_s)
        if proc.returncode in _INPUT_ERRORS:
            last = (proc.stderr.strip() or out.strip()).splitlines()
            raise PlannerFailure(f"Fast Downward could not read {problem}: {last[-1] if last else 'input error'}")
        solved = proc.returncode in _SOLVED and plan_file.is_file()
        if not solved and proc.returncode not in _UNSOLVABLE:
            raise PlannerFailure(f"Fast Downward failed on {problem} (exit code {proc.returncode})")
        plan = _read_plan(plan_file) if solved else []
    time_match = re.findall(r"Search time: ([\d.]+)s", out)
    return FDResult(
        solved=solved,
        unsolvable=proc.returncode in _UNSOLVABLE,
        plan=plan,
        expanded=_count(r"Expanded (\d+) state", out),
        generated=_count(r"Generated (\d+) state", out),
        evaluated=_count(r"Evaluated (\d+) state", out),
        search_time_s=float(time_match[-1]) if time_match else None,
        search_config=config,
    )


def _read_plan(path: Path) -> list[str]:
    plan = []
    for line in path.read_text().splitlines():
        line = line.strip()
        if line and not line.startswith(";"):
            name, args = split_action(line)
            plan.append(format_action(name, args))
    return plan
