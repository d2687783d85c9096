"""Classical baselines: Fast Downward searches.

Fast Downward reads the PDDL files itself, so its queries do not pass through the
oracle. As the paper counts them, its WMQ is the number of states it evaluated other than
the initial state (each one was reached by a transition). The returned plan is checked
through the world model by the runner like every other plan.
"""

from __future__ import annotations

import time
from typing import Literal

from pydantic import Field

from qplan.core.errors import DeadlineExceeded, PlannerFailure
from qplan.core.fastdownward import TimeLimitReached, run_fd
from qplan.core.records import SearchStats
from qplan.planners.base import Outcome, Planner, PlannerOptions, PlanningTask

FD_TIME_LIMIT_S = 300.0


class ClassicalOptions(PlannerOptions):
    search: Literal["astar", "wastar", "gbfs"] = Field("gbfs", description="Fast Downward search (set by the name)")
    heuristic: Literal["lmcut", "ff", "cg", "blind"] = Field("lmcut", description="heuristic (set by the name)")
    time_limit: float = Field(FD_TIME_LIMIT_S, gt=0, description="Fast Downward's own --overall-time-limit in "
                              "seconds, cut to the run's --deadline; with a budget the search is also stopped "
                              "once it has evaluated more states than the budget allows")


def fd_time_limit(deadline: float | None, limit: float = FD_TIME_LIMIT_S) -> float:
    """Fast Downward's own time limit: ``limit`` (the time_limit option), cut to the run's time left."""
    if deadline is None:
        return limit
    return max(1.0, min(limit, deadline - time.monotonic()))


class ClassicalPlanner(Planner):
    Options = ClassicalOptions
    problem_kinds = frozenset({"pddl"})

    def kind_refusal(self, kind: str, where: str) -> str:
        return f"{self.name} runs Fast Downward, which reads only PDDL; {where} is a {kind} task: use bfs or an LLM planner"

    def search(self, task: PlanningTask) -> Outcome:
        problem = task.problem
        if task.oracle.is_goal(task.oracle.initial_state):
            # Fast Downward refuses an empty goal; the empty plan solves it with no query.
            return Outcome(status="solved", plan=[], external_wmq=0)
        budget = task.oracle.budget
        limit = fd_time_limit(task.deadline, self.opts.time_limit)
        try:
            result = run_fd(problem.domain_path, problem.problem_path, self.opts.search, self.opts.heuristic,
                            timeout_s=limit, max_evaluated=None if budget is None else budget + 1)
        except TimeLimitReached:
            if limit < self.opts.time_limit:  # the run's deadline, not the option, set the limit
                raise DeadlineExceeded("the run passed its --deadline (Fast Downward was stopped)") from None
            raise
        except PlannerFailure:
            if task.deadline is not None and time.monotonic() >= task.deadline - 0.5:
                raise DeadlineExceeded("the run passed its --deadline (Fast Downward was stopped)") from None
            raise
        if result.budget_spent:
            return Outcome(status="budget_exhausted", external_wmq=max(result.evaluated - 1, 0),
                           failure_mode="budget_exhausted",
                           error=f"budget exhausted: Fast Downward was stopped after evaluating {result.evaluated} "
                                 f"states, more than a budget of {budget} allows")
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
