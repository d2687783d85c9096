"""Running Fast Downward from the up-fast-downward wheel (prebuilt binaries, no network).

The driver writes intermediate files into its working directory, so each run gets a
temporary directory of its own.
"""

from __future__ import annotations

import math
import re
import shutil
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

from qplan.core.actions import format_action, split_action
from qplan.core.children import Stopped, run_child
from qplan.core.errors import PlannerFailure
from qplan.core.wheels import wheel_file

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
_OUT_OF_TIME = {21, 23, 24, 232}  # 232: a component killed by SIGXCPU (its CPU limit), as 256 - 24
# Progress lines: "[g=3, 17 evaluated, 4 expanded, ...]" and "f = 5, 17 evaluated, ...".
_EVALUATED = re.compile(r"\b(\d+) evaluated\b")
_UNSUPPORTED = 34  # the search or heuristic cannot handle the task (lmcut and conditional effects)
# Handles conditional effects and axioms, so it stands in where the chosen heuristic cannot.
FALLBACK_HEURISTIC = "ff"


class TimeLimitReached(PlannerFailure):
    """Fast Downward stopped at its own time limit (or was killed just after it)."""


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
    budget_spent: bool = False  # stopped once it had evaluated more states than the budget allows


def driver_path() -> Path:
    return wheel_file("up_fast_downward", "downward/fast-downward.py", "up-fast-downward", "Fast Downward")


def search_config(search: str, heuristic: str) -> str:
    return SEARCHES[search].format(h=HEURISTICS[heuristic])


def _count(pattern: str, text: str) -> int:
    # The last report is the final one (searches print progress lines earlier).
    found = re.findall(pattern, text)
    return int(found[-1]) if found else 0


def run_fd(domain: str | Path, problem: str | Path, search: str = "astar", heuristic: str = "lmcut",
           timeout_s: float = 300.0, max_evaluated: int | None = None) -> FDResult:
    """Solve with Fast Downward; returns the plan in canonical action form and search counts.

    ``timeout_s`` goes to Fast Downward's own ``--overall-time-limit`` (a little later the
    process group is killed as a backstop). With ``max_evaluated`` the search is stopped as
    soon as its progress lines report more evaluated states than that.
    """
    config = search_config(search, heuristic)
    limit = max(1, math.ceil(timeout_s))
    with tempfile.TemporaryDirectory(prefix="qplan-fd-") as work:
        plan_file = Path(work) / "plan"
        # Line-buffered output, so progress lines (and the budget check on them) come as they happen.
        line_buffered = [shutil.which("stdbuf"), "-oL"] if shutil.which("stdbuf") else []
        cmd = [*line_buffered, sys.executable, "-u", str(driver_path()), "--overall-time-limit", f"{limit}s",
               "--plan-file", str(plan_file),
               str(Path(domain).resolve()), str(Path(problem).resolve()), "--search", config]
        seen = [0]

        def watch(line: str) -> str | None:
            found = _EVALUATED.search(line)
            if found:
                seen[0] = max(seen[0], int(found.group(1)))
                if max_evaluated is not None and seen[0] > max_evaluated:
                    return "budget"
            return None

        try:
            code, out, err = run_child(cmd, work, limit + 15, watch)
        except Stopped:
            return FDResult(solved=False, unsolvable=False, plan=[], expanded=0, generated=0, evaluated=seen[0],
                            search_time_s=None, search_config=config, budget_spent=True)
        if code is None or code in _OUT_OF_TIME:
            raise TimeLimitReached(f"Fast Downward ran past its time limit of {limit} s on {problem}")
        if code == _UNSUPPORTED and heuristic != FALLBACK_HEURISTIC:
            # The search config actually run is in the result (and so in the trace's note).
            return run_fd(domain, problem, search, FALLBACK_HEURISTIC, timeout_s, max_evaluated)
        if code in _INPUT_ERRORS:
            last = (err.strip() or out.strip()).splitlines()
            raise PlannerFailure(f"Fast Downward could not read {problem}: {last[-1] if last else 'input error'}")
        solved = code in _SOLVED and plan_file.is_file()
        if not solved and code not in _UNSOLVABLE:
            raise PlannerFailure(f"Fast Downward failed on {problem} (exit code {code})")
        plan = _read_plan(plan_file) if solved else []
    time_match = re.findall(r"Search time: ([\d.]+)s", out)
    return FDResult(
        solved=solved,
        unsolvable=code in _UNSOLVABLE,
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
