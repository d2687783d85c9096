"""Ground truth for tests: breadth-first search straight on a world model (no oracle, no counts),
and qplan's own STRIPS successor to cross-check pddlgym's."""

from __future__ import annotations

from collections import deque
from collections.abc import Hashable

from qplan.core.search import backtrack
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
                raise RuntimeError(f"breadth-first search stopped after {max_states} states")
            frontier.append(child)
    return None


def strips_successor(world, state, action: str):
    """The successor by our own STRIPS operators of a PDDLWorld, without pddlgym."""
    return next(op for op in world.operators if op.text == action).apply(state)
