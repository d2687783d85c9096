"""Blind breadth-first search through the oracle: a baseline for any world model.

Unlike Fast Downward it needs no PDDL, so it also runs on the cooking simulator. Every
transition it tries is a world-model query; it expands states in order and stops at the first
goal it generates, so its plan is a shortest one.
"""

from __future__ import annotations

from collections import deque

from qplan.core.search import backtrack
from qplan.planners.base import Outcome, Planner, PlanningTask


class BreadthFirst(Planner):
    def search(self, task: PlanningTask) -> Outcome:
        oracle = task.oracle
        start = oracle.initial_state
        if oracle.is_goal(start):
            return Outcome(status="solved", plan=[])
        parent = {start: None}
        frontier = deque([start])
        expanded = 0
        while frontier:
            state = frontier.popleft()
            expanded += 1
            for action in oracle.valid_actions(state):
                answer = oracle.query(state, action)
                child = answer.next_state
                if not answer.ok or child in parent:
                    continue
                parent[child] = (state, answer.action)
                if oracle.is_goal(child):
                    oracle.note(f"breadth-first search: expanded {expanded} states", expanded=expanded)
                    return Outcome(status="solved", plan=backtrack(parent, child), steps=expanded)
                frontier.append(child)
        return Outcome(status="no_plan", failure_mode="search_exhausted", error="no state reachable from the start is a goal")
