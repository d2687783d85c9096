"""AutoToS's checks of one transition, run next to the model's code in the checked search.

Each check takes the parent and the successor a model's function produced and returns None
when the successor passes, or the name of the rule it breaks; qplan's side turns the name
into AutoToS's message (qplan.planners.autotos_domains). Stdlib only: the worker loads it.
"""

from __future__ import annotations


def blocksworld(parent: dict, state: dict) -> str | None:
    holding, arm_empty = state["holding"], state["arm-empty"]
    if holding:
        if arm_empty:
            return "arm"
    elif not arm_empty:
        return "no_arm"
    if len(state.get("clear")) != len(state.get("on-table")):
        return "towers"
    return None


def sokoban(parent: dict, state: dict) -> str | None:
    stones = set(state["at-stone"])
    if len(stones) < len(state["at-stone"]):
        return "two_stones"
    if state["at-player"] in stones:
        return "stone_player"
    return None


CHECKS = {"blocksworld": blocksworld, "sokoban": sokoban}
