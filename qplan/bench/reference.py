"""The paper's published numbers, as a reference series beside a user's own runs.

Success is within 20 WMQ; mean WMQ as the paper reports it. Blocksworld figures are the main
text's (600 PlanBench problems, GPT-4-turbo); the other domains come from its domain figure and
appendix tables (100 problems each). LLM calls and prompt tokens per run are the paper's
Blocksworld table.
"""

from __future__ import annotations

import csv
from pathlib import Path

BUDGET = 20

PAPER = {
    # domain -> planner -> (success, mean WMQ or None)
    "blocksworld": {
        "boomerang": (0.78, 12.15), "react": (0.52, 13.06), "toi-dfs": (0.37, 16.91), "toi-bfs": (0.29, 17.95),
        "classical": (0.63, 14.67),
    },
    "logistics": {"boomerang": (0.82, 15.52), "toi-dfs": (0.04, None), "classical": (0.05, 81.98)},
    "grippers": {"boomerang": (0.89, 11.39), "toi-dfs": (0.31, None), "classical": (0.13, 112.25)},
    "cooking": {"boomerang": (0.57, None), "toi-dfs": (0.17, None)},
}
PAPER_LLM = {  # planner -> (LLM calls per run, prompt tokens per run), Blocksworld
    "io": (1.00, 583.92), "io-cot": (1.00, 1069.28), "react": (13.69, 51262.80), "toi-bfs": (39.58, 32163.30),
    "toi-dfs": (28.32, 23454.00), "boomerang": (5.69, 38235.73),
}
_RUN_NAMES = {"boomerang": "boomerang", "ReAct": "react", "ToI-BFS": "toi-bfs", "ToI-DFS": "toi-dfs",
              "classical": "classical:astar-lmcut"}


def domain_family(domain: str) -> str:
    name = domain.lower()
    for family in ("blocksworld", "logistics", "gripper", "cooking"):
        if family in name:
            return "grippers" if family == "gripper" else family
    return name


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
