"""Classical baselines: Fast Downward searches.

Fast Downward reads the PDDL files itself, so its queries do not pass through the
oracle. As the paper counts them, its WMQ is the number of states it evaluated other than
the initial state (each one was reached by a transition). The returned plan is checked
through the world model by the runner like every other plan.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from qplan.core.fastdownward import run_fd
from qplan.core.records import SearchStats
from qplan.planners.base import Outcome, Planner, PlannerOptions, PlanningTask


class ClassicalOptions(PlannerOptions):
    search: Literal["astar", "wastar", "gbfs"] = Field("gbfs", description="Fast Downward search (set by the name)")
    heuristic: Literal["lmcut", "ff", "cg", "blind"] = Field("lmcut", description="heuristic (set by the name)")


class ClassicalPlanner(Planner):
    Options = ClassicalOptions
    problem_kinds = frozenset({"pddl"})

    def kind_refusal(self, kind: str, where: str) -> str:
        return f"{self.name} runs Fast Downward, which reads only PDDL; {where} is a {kind} task: use bfs or an LLM planner"

    def search(self, task: PlanningTask) -> Outcome:
        problem = task.problem
        result = run_fd(problem.domain_path, problem.problem_path, self.opts.search, self.opts.heuristic)
        stats = SearchStats(expanded=result.expanded, generated=result.generated,
                            evaluated=result.evaluated, search_time_s=result.search_time_s)
        wmq = max(result.evaluated - 1, 0)
        task.oracle.note(
            f"Fast Downward {result.search_config}: expanded {stats.expanded}, "
            f"generated {stats.generated}, evaluated {stats.evaluated} states",
            search=result.search_config, plan=result.plan, **stats.model_dump(exclude={"search_time_s"}),
        )
        if not result.solved:
            return Outcome(status="no_plan", external_wmq=wmq, search_stats=stats,
                           error="Fast Downward proved the problem unsolvable")
        return Outcome(status="solved", plan=result.plan, external_wmq=wmq, search_stats=stats)
