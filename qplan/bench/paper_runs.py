"""Replaying the paper's recorded Boomerang runs through qplan and comparing outcomes.

Each transcript line holds the model's responses for one PlanBench problem and the recorded
outcome (reached goal, edges expanded = WMQ). Running ``boomerang`` with the recorded model
``replay/<transcripts>`` must reproduce them.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from qplan.bench.run import RunOptions, run_planner
from qplan.domains.load import load_problem


@dataclass
class Replayed:
    problem: str
    recorded_goal: bool
    recorded_wmq: int
    goal: bool
    wmq: int
    status: str
    llm_calls: int
    responses: int

    @property
    def matches(self) -> bool:
        return self.goal == self.recorded_goal and self.wmq == self.recorded_wmq


def replay_transcripts(transcripts: Path, planbench_blocksworld: Path, parse: str = "paper",
                       limit: int | None = None) -> list[Replayed]:
    rows = [json.loads(line) for line in transcripts.read_text().splitlines() if line.strip()][:limit]
    out = []
    for row in rows:
        problem = load_problem(planbench_blocksworld / row["problem"])
        options = RunOptions(budget=None, max_steps=20, model=f"replay/{transcripts}", cache="off",
                             planner_options={"parse": parse})
        result, _ = run_planner(problem, "boomerang", options)
        out.append(Replayed(problem=row["problem"], recorded_goal=bool(row["reached_goal"]),
                            recorded_wmq=int(row["total_edges_expanded"]), goal=result.status == "solved",
                            wmq=result.wmq, status=result.status, llm_calls=result.llm_calls,
                            responses=len(row["responses"])))
    return out
