"""A planner from outside qplan: greedy best-first search on the number of unmet goal facts.

It works on any world model: it reads nothing but the oracle (transitions, valid actions, the
goal test and the unmet goal facts), like every qplan planner.
"""

from __future__ import annotations

import heapq

from pydantic import Field

from qplan.core.search import backtrack
from qplan.planners.base import Outcome, Planner, PlannerOptions, PlanningTask


class GreedyUnmet(Planner):
    """Greedy best-first search: expand the state with the fewest unmet goal facts first."""

    family = "search"

    class Options(PlannerOptions):
        max_expansions: int = Field(10_000, ge=1, description="states to expand before giving up")

    def search(self, task: PlanningTask) -> Outcome:
        oracle = task.oracle
        start = oracle.initial_state
        if oracle.is_goal(start):
            return Outcome(status="solved")
        parent = {start: None}
        tie = 0  # first come, first served among equals: the search is deterministic
        frontier = [(len(oracle.unmet_goals(start)), tie, start)]
        expanded = 0
        while frontier and expanded < self.opts.max_expansions:
            _, _, state = heapq.heappop(frontier)
            expanded += 1
            for action in oracle.valid_actions(state):
                answer = oracle.query(state, action)
                child = answer.next_state
                if not answer.ok or child in parent:
                    continue
                parent[child] = (state, answer.action)
                if oracle.is_goal(child):
                    return Outcome(status="solved", plan=backtrack(parent, child), steps=expanded)
                tie += 1
                heapq.heappush(frontier, (len(oracle.unmet_goals(child)), tie, child))
        return Outcome(status="no_plan", failure_mode="search_exhausted", steps=expanded,
                       error=f"no goal found after expanding {expanded} states")
