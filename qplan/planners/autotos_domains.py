"""The dictionary states AutoToS's prompts describe, and its per-domain rules.

Blocksworld states are ``{'clear': [...], 'on-table': [...], 'arm-empty': bool, 'holding':
block or None, 'on': [(top, below), ...]}`` and goals the same without the arm; Sokoban
states are ``{'at-player': (row, col), 'at-stone': [(row, col), ...]}`` with a grid of 0
(free), 1 (wall) and 2 (goal cell). Any other PDDL domain uses one key per predicate. The
rules here — reading a plan out of a path of states, AutoToS's "complex validation" of a
successor — are plain functions of the data, run by qplan on values the sandbox returned.
"""

from __future__ import annotations

import re

_FACT = re.compile(r"^\(?\s*([^\s(),]+)\s*(?:\(([^()]*)\))?\s*\)?$")


def fact_parts(fact: str) -> tuple[str, tuple[str, ...]]:
    """``on(a,b)`` (qplan's fact form) or ``(on a b)`` -> ("on", ("a", "b"))."""
    text = fact.strip()
    if text.startswith("("):
        words = text.strip("()").split()
        return words[0], tuple(words[1:])
    match = _FACT.match(text)
    if not match:
        return text, ()
    args = tuple(a.strip() for a in (match.group(2) or "").split(",") if a.strip())
    return match.group(1), args


# -- Blocksworld ----------------------------------------------------------------------------
def blocks_state(facts: list[str]) -> dict:
    state = {"clear": [], "on-table": [], "arm-empty": False, "holding": None, "on": []}
    for fact in facts:
        name, args = fact_parts(fact)
        if name == "clear":
            state["clear"].append(args[0])
        elif name == "ontable":
            state["on-table"].append(args[0])
        elif name == "handempty":
            state["arm-empty"] = True
        elif name == "holding":
            state["holding"] = args[0]
        elif name == "on":
            state["on"].append((args[0], args[1]))
    return state


def blocks_goal(facts: list[str]) -> dict:
    goal = blocks_state(facts)
    del goal["arm-empty"], goal["holding"]
    return goal


def blocks_facts(state: dict) -> list[str]:
    """The PDDL facts of a Blocksworld dictionary (goals have no arm keys)."""
    facts = [f"(clear {b})" for b in state.get("clear", [])] + [f"(ontable {b})" for b in state.get("on-table", [])]
    facts += [f"(on {a} {b})" for a, b in state.get("on", [])]
    if state.get("arm-empty"):
        facts.append("(handempty)")
    if state.get("holding") is not None:
        facts.append(f"(holding {state['holding']})")
    return facts


def fix_blocks(state: dict) -> dict:
    """AutoToS's test states as it reads them from JSON: pairs in 'on' become tuples."""
    state["on"] = [tuple(x) for x in state["on"]]
    return state


def blocks_action(s: dict, t: dict) -> str | None:
    """AutoToS's reading of one transition as an action, or None when it is none of the four."""
    block = t["holding"]
    if block is not None:
        if len(s["on"]) == len(t["on"]) and len(s["on-table"]) == len(t["on-table"]) + 1:
            return f"(pick-up {block})"
        if len(s["on"]) == len(t["on"]) + 1 and len(s["on-table"]) == len(t["on-table"]):
            gone = [x for x in s["on"] if x not in t["on"]]
            if len(gone) == 1 and gone[0][0] == block:
                return f"(unstack {block} {gone[0][1]})"
        return None
    block = s["holding"]
    if len(s["on"]) == len(t["on"]) and len(s["on-table"]) == len(t["on-table"]) - 1:
        return f"(put-down {block})"
    if len(s["on"]) == len(t["on"]) - 1 and len(s["on-table"]) == len(t["on-table"]):
        new = [x for x in t["on"] if x not in s["on"]]
        if len(new) == 1 and new[0][0] == block:
            return f"(stack {block} {new[0][1]})"
    return None


def blocks_plan(path: list) -> list[str | None]:
    out = []
    for s, t in zip(path, path[1:], strict=False):
        try:
            out.append(blocks_action(s, t))
        except (KeyError, TypeError, IndexError):
            out.append(None)
    return out


# -- Sokoban -------------------------------------------------------------------------------
def sokoban_plan(path: list, grid: list) -> list[str]:
    """AutoToS's reading of a Sokoban path as actions of the sokoban-sequential domain."""
    def direction(fx, fy, tx, ty):
        if fx > tx:
            return "dir-left"
        if fx < tx:
            return "dir-right"
        return "dir-up" if fy > ty else "dir-down"

    stone_ids = {stone: f"{n:02}" for n, stone in enumerate(path[0]["at-stone"], start=1)}
    plan = []
    for s, t in zip(path, path[1:], strict=False):
        before, after = set(s["at-stone"]), set(t["at-stone"])
        moved = after - before
        (fx, fy), (tx, ty) = s["at-player"], t["at-player"]
        way = direction(fx, fy, tx, ty)
        if not moved:
            plan.append(f"(move player-01 pos-{fx + 1:02}-{fy + 1:02} pos-{tx + 1:02}-{ty + 1:02} {way})")
            continue
        sx, sy = next(iter(moved))
        kind = "goal" if grid[sx][sy] == 2 else "nongoal"
        old = next(iter(before - after))
        stone = stone_ids.pop(old)
        stone_ids[(sx, sy)] = stone
        plan.append(f"(push-to-{kind} player-01 stone-{stone} pos-{fx + 1:02}-{fy + 1:02} "
                    f"pos-{tx + 1:02}-{ty + 1:02} pos-{sx + 1:02}-{sy + 1:02} {way})")
    return plan


# -- any PDDL domain -------------------------------------------------------------------------
def generic_state(facts: list[str], predicates: dict[str, int]) -> dict:
    """One key per predicate (sorted): argument tuples, or a truth value for nullary ones."""
    state: dict = {name: ([] if arity else False) for name, arity in sorted(predicates.items())}
    for fact in facts:
        name, args = fact_parts(fact)
        if name not in state:
            state[name] = [] if args else False
        if args:
            state[name].append(tuple(args))
        else:
            state[name] = True
    for value in state.values():
        if isinstance(value, list):
            value.sort()
    return state


def generic_goal(facts: list[str]) -> dict:
    goal: dict = {}
    for fact in facts:
        name, args = fact_parts(fact)
        if args:
            goal.setdefault(name, []).append(tuple(args))
        else:
            goal[name] = True
    return {k: sorted(v) if isinstance(v, list) else v for k, v in sorted(goal.items())}


def generic_key(state: object) -> frozenset | None:
    """The set of facts a generic dictionary state stands for (None when it is not one)."""
    if not isinstance(state, dict):
        return None
    out = set()
    try:
        for name, value in state.items():
            if value is True:
                out.add((name, ()))
            elif isinstance(value, (list, tuple, set, frozenset)):
                for args in value:
                    out.add((name, tuple(args) if isinstance(args, (list, tuple)) else (args,)))
    except TypeError:
        return None
    return frozenset(out)
