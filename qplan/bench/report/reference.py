"""The paper's published numbers, as a reference series beside a user's own runs.

Every qplan domain has one canonical name (PlanBench's ``blocksworld-4ops`` and qplan's
``blocksworld`` are both ``blocksworld``) and a declared counterpart in the paper, or none
(qplan's single-robot ``gripper`` is not the paper's multi-robot Grippers). Reference rows
and markers are shown only for that counterpart.

Success is within 20 WMQ. A mean WMQ is either *capped* (failures counted at 20 queries, as
the paper's main text and histograms count them) or *uncapped* (every query a search made,
as its appendix tables count Fast Downward's); each value says which. Blocksworld figures are
the main text's (600 PlanBench problems, GPT-4-turbo); the other domains come from the domain
comparison and the appendix tables (100 problems each). LLM calls and prompt tokens per run are
the paper's Blocksworld table.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

BUDGET = 20


@dataclass(frozen=True)
class PaperDomain:
    name: str  # qplan's canonical name
    paper: str | None  # the paper's counterpart, None when the paper has no such domain
    aliases: tuple[str, ...] = ()


DOMAINS = {
    "blocksworld": PaperDomain("blocksworld", "Blocksworld (PlanBench, 600 problems)", ("blocksworld-4ops",)),
    "logistics": PaperDomain("logistics", "Logistics (100 problems)", ("logistics-strips",)),
    "grippers": PaperDomain("grippers", "Grippers (100 problems)"),
    "gripper": PaperDomain("gripper", None),
    "cooking": PaperDomain("cooking", "Robotouille (100 problems)", ("robotouille",)),
}
_ALIASES = {alias: d.name for d in DOMAINS.values() for alias in (d.name, *d.aliases)}


def canonical_domain(name: str) -> str:
    """The one name a domain is grouped and compared under."""
    return _ALIASES.get(name.strip().lower(), name)


def paper_counterpart(domain: str) -> str | None:
    """The key of the paper's figures for ``domain``, or None when the paper has none."""
    found = DOMAINS.get(canonical_domain(domain))
    return found.name if found is not None and found.paper is not None else None


@dataclass(frozen=True)
class PaperValue:
    success: float
    mean_wmq: float | None = None  # uncapped: every query counted
    mean_wmq_capped: float | None = None  # failures counted at the 20-query budget
    source: str = ""
    setting: str = "gpt-4-turbo"  # the model, or the classical planner's configuration
    search: tuple[str, str] | None = None  # a classical row's (search, heuristic), as qplan names them


PAPER: dict[str, dict[str, PaperValue]] = {
    "blocksworld": {
        "boomerang": PaperValue(0.78, mean_wmq_capped=12.15, source="main text, success figure"),
        "react": PaperValue(0.52, mean_wmq_capped=13.06, source="main text, success figure"),
        "toi-dfs": PaperValue(0.37, mean_wmq_capped=16.91, source="main text, success figure"),
        "toi-bfs": PaperValue(0.29, mean_wmq_capped=17.95, source="main text, success figure"),
        "classical": PaperValue(0.63, mean_wmq=17.75, mean_wmq_capped=14.67, setting="FD gbfs+lmcut",
                                search=("gbfs", "lmcut"), source="capped: main text; uncapped: appendix table (best-first, LM-cut)"),
    },
    "logistics": {
        "boomerang": PaperValue(0.82, mean_wmq=15.52, source="appendix table"),
        "toi-dfs": PaperValue(0.04, source="domain comparison"),
        "classical": PaperValue(0.05, mean_wmq=81.98, setting="FD causal graph",
                                search=("gbfs", "cg"), source="appendix table"),
    },
    "grippers": {
        "boomerang": PaperValue(0.89, mean_wmq=11.39, source="appendix table"),
        "toi-dfs": PaperValue(0.31, source="domain comparison"),
        "classical": PaperValue(0.13, mean_wmq=112.25, setting="FD gbfs+ff",
                                search=("gbfs", "ff"), source="appendix table"),
    },
    "cooking": {
        "boomerang": PaperValue(0.57, source="domain comparison (Robotouille)"),
        "toi-dfs": PaperValue(0.17, source="domain comparison (Robotouille)"),
    },
}
PAPER_LLM = {  # planner -> (LLM calls per run, prompt tokens per run), Blocksworld
    "io": (1.00, 583.92), "io-cot": (1.00, 1069.28), "react": (13.69, 51262.80), "toi-bfs": (39.58, 32163.30),
    "toi-dfs": (28.32, 23454.00), "boomerang": (5.69, 38235.73),
}
_RUN_NAMES = {"boomerang": "boomerang", "ReAct": "react", "ToI-BFS": "toi-bfs", "ToI-DFS": "toi-dfs",
              "classical": "classical:astar-lmcut"}


def paper_planner(planner: str) -> str:
    """The paper's row a qplan planner is compared with (every Fast Downward configuration
    with the paper's best classical planner for that domain)."""
    return "classical" if planner.startswith("classical") else planner


def classical_search(planner: str) -> tuple[str, str] | None:
    """(search, heuristic) of a ``classical`` or ``classical:SEARCH-HEURISTIC`` planner name."""
    if planner == "classical":
        return ("gbfs", "lmcut")  # the registry's preset for the bare name
    if planner.startswith("classical:") and "-" in planner:
        search, _, heuristic = planner.removeprefix("classical:").partition("-")
        return (search, heuristic)
    return None


def paper_value(domain: str, planner: str) -> PaperValue | None:
    counterpart = paper_counterpart(domain)
    return PAPER.get(counterpart or "", {}).get(paper_planner(planner))


def recorded_curves(paper_runs: Path) -> dict[str, list[tuple[int, float]]]:
    """Success-vs-budget curves from the paper's recorded per-problem results (Blocksworld)."""
    outcomes: dict[str, list[tuple[bool, int]]] = {}
    for path in sorted(paper_runs.glob("*__results.csv")):
        planner = _RUN_NAMES.get(path.name.split("__")[0])
        if planner is None:
            continue
        with path.open() as handle:
            for row in csv.DictReader(handle):
                outcomes.setdefault(planner, []).append((row["reached_goal"] == "True", int(row["total_edges_expanded"])))
    return {p: [(b, sum(1 for ok, w in rows if ok and w <= b) / len(rows)) for b in range(1, BUDGET + 1)]
            for p, rows in outcomes.items()}
