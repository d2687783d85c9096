"""Breadth-first search over any world model: shortest plans without Fast Downward.

Used to check optimal lengths independently and for world models that are not PDDL.
It calls the world model directly, so it is a tool for ground truth, not a planner
whose queries are counted.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Hashable

from qplan.core.errors import PlannerFailure
from qplan.core.world import WorldModel


def shortest_plan(world: WorldModel, max_states: int = 2_000_000) -> list[str] | None:
    """A shortest action list from the initial state to a goal state, or None if none exists."""
    start = world.initial_state()
    if world.is_goal(start):
        return []
    parent: dict[Hashable, tuple[Hashable, str] | None] = {start: None}
    frontier = deque([start])
    while frontier:
        state = frontier.popleft()
        for action in world.valid_actions(state):
            child = world.step(state, action)
            if child in parent:
                continue
            parent[child] = (state, action)
            if world.is_goal(child):
                return backtrack(parent, child)
            if len(parent) > max_states:
                raise PlannerFailure(f"breadth-first search stopped after {max_states} states")
            frontier.append(child)
    return None


def backtrack(parent: dict, state: Hashable) -> list[str]:
    """The actions leading to ``state``, from a map child -> (parent, action), None at the root."""
    actions = []
    while parent[state] is not None:
        state, action = parent[state]
        actions.append(action)
    return actions[::-1]
