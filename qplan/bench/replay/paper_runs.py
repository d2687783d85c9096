"""Replaying the paper's recorded runs through qplan and comparing outcomes.

Each transcript line holds the model's responses for one PlanBench problem and the recorded
outcome (reached goal, edges expanded = WMQ, nodes, plan). Running a planner with the
recorded model ``replay/<transcripts>`` (and, for ToI, the recorded order of offered
actions) must reproduce them: Boomerang with ``parse=paper``, the others with
``profile=paper``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from qplan.bench.run import RunOptions, run_planner
from qplan.core.errors import TranscriptError
from qplan.core.transcripts import canonical, read_rows, recorded_order
from qplan.domains.load import load_problem
from qplan.llm.store import Store

# Which planner recorded each shared transcripts file (by the start of its name).
PLANNER_OF_FILE = {"boomerang": "boomerang", "react": "react", "toi_dfs": "toi-dfs", "toi_bfs": "toi-bfs"}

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
    recorded_nodes: int | None = None
    nodes: int | None = None
    recorded_plan: list[str] | None = None
    plan: list[str] = field(default_factory=list)
    error: str | None = None
    order_misses: int = 0

    @property
    def matches(self) -> bool:
        """Goal and WMQ as recorded: the figure the faithfulness check reports."""
        return self.goal == self.recorded_goal and self.wmq == self.recorded_wmq

    @property
    def exact(self) -> bool:
        """Goal, WMQ, nodes and the plan of a success as recorded, every recorded response used,
        and the run not cut short by asking for more responses than were recorded."""
        same_nodes = self.recorded_nodes is None or self.nodes == self.recorded_nodes
        same_plan = self.recorded_plan is None or not self.goal or self.plan == self.recorded_plan
        return (self.matches and same_nodes and same_plan and self.llm_calls == self.responses
                and self.status != "error")


def planner_of(transcripts: str | Path) -> str:
    name = Path(transcripts).name
    for prefix, planner in PLANNER_OF_FILE.items():
        if name.startswith(prefix):
            return planner
    raise TranscriptError(f"cannot tell which planner recorded {name}; pass the planner")


def replay_row(row: dict, transcripts: Path, planbench_blocksworld: Path, planner: str, options: dict,
               action_order: str = "recorded", store: object = None) -> Replayed:
    problem = load_problem(planbench_blocksworld / row["problem"])
    order = recorded_order(transcripts, problem.key) if action_order == "recorded" else action_order
    run = RunOptions(budget=None, max_steps=20, model=f"replay/{transcripts}", cache="off",
                     planner_options=dict(options), action_order=order, llm_store=store)
    result, trace = run_planner(problem, planner, run)
    with_translations = options.get("render") == "llm" and "responses_with_translations" in row
    responses = row["responses_with_translations"] if with_translations else row["responses"]
    return Replayed(problem=row["problem"], recorded_goal=bool(row["reached_goal"]),
                    recorded_wmq=int(row["total_edges_expanded"]), goal=result.status == "solved",
                    wmq=result.wmq, status=result.status, llm_calls=result.llm_calls, responses=len(responses),
                    recorded_nodes=row.get("total_nodes_expanded"), nodes=len(trace.states),
                    recorded_plan=row.get("actual_plan") and [canonical(a) for a in row["actual_plan"]],
                    plan=list(result.plan), error=result.error,
                    order_misses=getattr(order, "misses", 0))


def replay_transcripts(transcripts: Path, planbench_blocksworld: Path, parse: str = "paper",
                       limit: int | None = None, planner: str | None = None, options: dict | None = None,
                       action_order: str = "recorded") -> list[Replayed]:
    """Replay every line (or the first ``limit``). ``options`` are the planner options
    (default: Boomerang's ``parse``); ``action_order`` is ``recorded`` or ``sorted``."""
    planner = planner or planner_of(transcripts)
    if options is None:
        options = {"parse": parse} if planner == "boomerang" else {"profile": "paper"}
    rows = read_rows(transcripts)[:limit]
    store = Store()  # one connection to the call log for the whole file, not one a row
    return [replay_row(row, Path(transcripts), planbench_blocksworld, planner, options, action_order, store)
            for row in rows]
