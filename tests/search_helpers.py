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


def strips_shortest_plan(world) -> list[str] | None:
    """Breadth-first search over a PDDLWorld's own ground STRIPS operators (no pddlgym).

    States are bit sets of fact numbers, and each operator is filed under the precondition
    fact most operators share, so a state tries only the groups whose key fact it holds:
    the same search as ``shortest_plan`` on ``strips_successor``, about ten times faster.
    """
    number: dict = {}

    def facts(atoms) -> list[int]:
        return [number.setdefault(atom, len(number)) for atom in atoms]

    def bits(ids) -> int:
        mask = 0
        for i in ids:
            mask |= 1 << i
        return mask

    ops = [(facts(op.pre), bits(facts(op.add)), bits(facts(op.delete)), op.text) for op in world.operators]
    uses: dict[int, int] = {}
    for pre, *_ in ops:
        for f in pre:
            uses[f] = uses.get(f, 0) + 1
    groups: dict[int, list] = {}
    for pre, add, delete, text in ops:
        key = max(pre, key=lambda f: (uses[f], -f)) if pre else -1
        groups.setdefault(key, []).append((bits(pre), add, delete, text))
    keyed = [(0 if key < 0 else 1 << key, group) for key, group in groups.items()]
    start, goal = bits(facts(world.initial_state())), bits(facts(world.problem.goal))
    if start & goal == goal:
        return []
    parent = {start: start}  # parents only: the action between two states is found again at the end
    frontier = [start]
    while frontier:
        following = []
        for state in frontier:
            for key, group in keyed:
                if state & key != key:
                    continue
                for pre, add, delete, _ in group:
                    if state & pre != pre:
                        continue
                    child = (state & ~delete) | add
                    if child in parent:
                        continue
                    parent[child] = state
                    if child & goal == goal:
                        return _path_back(parent, keyed, child)
                    following.append(child)
        frontier = following
    return None


def _path_back(parent: dict, keyed: list, state: int) -> list[str]:
    actions = []
    while parent[state] != state:
        before = parent[state]
        actions.append(next(text for key, group in keyed if before & key == key
                            for pre, add, delete, text in group
                            if before & pre == pre and (before & ~delete) | add == state))
        state = before
    return actions[::-1]
