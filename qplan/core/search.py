"""Following parent links back from a found state: shared by every search that records them."""

from __future__ import annotations

from collections.abc import Hashable


def backtrack(parent: dict, state: Hashable) -> list[str]:
    """The actions leading to ``state``, from a map child -> (parent, action), None at the root."""
    actions = []
    while parent[state] is not None:
        state, action = parent[state]
        actions.append(action)
    return actions[::-1]
