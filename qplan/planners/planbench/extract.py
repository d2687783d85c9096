"""PlanBench's rules for reading a plan out of a model's reply (its ``text_to_pddl``).

Each rule is a function of the reply and the domain's action names and arities; the result is
the plan as PDDL lines, ``(unstack d c)``. The rules reproduce PlanBench's behaviour, quirks
included, because its verdicts were made on what they extract:

- Blocksworld, natural language (``blocksworld_plan``): the reply is lower-cased; only what
  follows ``[plan]`` (and precedes ``[plan end]``) is read; the English action words ("pick
  up", "put down") become PDDL names; a line is an action when one of its words is an action
  name (the first in the domain's order wins) and it names exactly as many distinct blocks
  ("red block") as the action takes, ordered by where they first appear.
- Logistics, natural language (``logistics_plan``): each line, lower-cased, may start with a
  list number; its first word must be an action verb (load, unload, drive, fly); the objects
  are the words with a digit (``package_0`` -> ``p0``, ``location_1_0`` -> ``l1-0``); the verb
  gets ``-airplane`` or ``-truck`` from the vehicle named; a drive with three objects gets the
  city of its second. A line these rules cannot read makes the whole reply unreadable, as it
  made PlanBench's extraction fail. Words of a remark in parentheses are read too, so
  ``(city_1 to city_2)`` adds ``(1`` and ``c2)`` to the line; PlanBench's recorded plans are
  then what a plan reader takes of each such line, from its opening bracket up to the next
  bracket (``as_recorded``), which keeps ``c2`` in ``... l2-0 c0 c2))`` and leaves out all of
  ``(1 c2)`` in ``... l2-0 (1 c2))``.
- State tracking (``tracked_actions``): only the text after ``Action:`` of each line is read,
  then by the natural-language rule of the domain.
- PDDL (``pddl_plan``): every innermost parenthesised group of the lower-cased reply whose first
  word is one of the domain's actions, in order; arities are not checked (VAL judges them).
  PlanBench's code for this rule is not in its published reference files; the rule is the one
  its recorded PDDL runs show.
"""

from __future__ import annotations

import re
from collections.abc import Mapping

from qplan.core.errors import QplanError
from qplan.planners.planbench.vocab import BLOCK_COLOURS, Vocabulary


class ExtractionError(QplanError):
    """The reply cannot be read by PlanBench's rules (PlanBench's ``could_not_extract``)."""


def text_action(name: str, vocab: Vocabulary) -> str:
    """How a PDDL action name is written in English text: the name with spaces for hyphens when
    its template starts with the name's first part (pick-up -> "pick up"), else the
    template's first word."""
    word = vocab.actions[name].split(" ")[0]
    return name.replace("-", " ") if word in name else word


def plan_section(text: str) -> str:
    """The part of a lower-cased reply that holds the plan: after ``### plan:``, then after
    ``[plan]`` and before ``[plan end]`` when those markers are there."""
    if "### plan:" in text:
        text = text.split("### plan:")[1]
    if "[plan]" in text:
        text = text.split("[plan]")[1]
        if "[plan end]" in text:
            text = text.split("[plan end]")[0]
    return text


def blocks_in_order(line: str, names: list[str]) -> list[str]:
    """The block names a line mentions, each once, ordered by first appearance."""
    found = sorted((line.index(name), name) for name in names if name in line)
    return [name for _, name in found]


def blocksworld_plan(reply: str, actions: Mapping[str, int], vocab: Vocabulary) -> tuple[list[str], list[str]]:
    """(PDDL plan lines, the same with colour names) from a natural-language Blocksworld reply."""
    names = [a.lower() for a in actions]
    text = plan_section(reply.lower().strip())
    for name in names:
        text = text.replace(text_action(name, vocab), name)
    block_names = [f"{colour} block" for colour in BLOCK_COLOURS.values()]
    letter = {f"{colour} block": key for key, colour in BLOCK_COLOURS.items()}
    plan, readable = [], []
    for line in (raw.strip() for raw in text.split("\n")):
        line = line.replace("*", "")
        words = line.split()
        chosen = next((name for name in names if name in words), None)
        if chosen is None:
            continue
        blocks = blocks_in_order(line, block_names)
        if len(blocks) != actions[chosen]:
            continue
        plan.append("(" + " ".join([chosen, *(letter[b] for b in blocks)]) + ")")
        readable.append("(" + " ".join([chosen, *(b.removesuffix(" block") for b in blocks)]) + ")")
    return plan, readable


_NUMBERED = re.compile(r"^(\d\.|\d\d\.)")


def logistics_objects(line: str) -> list[str]:
    """Objects of a Logistics line: each word with a digit, as kind letter + digits joined by
    hyphens (``location_1_0`` -> ``l1-0``)."""
    return [word[0] + "-".join(word.split("_")[1:]) for word in line.split() if any(c.isdigit() for c in word)]


_READ_BACK = re.compile(r"\(([^()]*)")


def as_recorded(action: str) -> str:
    """A Logistics action as PlanBench's recorded plans hold it: from the opening bracket up to
    the next bracket of either kind, ``(fly-airplane a0 l1-0 (1 c0))`` -> ``(fly-airplane a0
    l1-0)``, ``(drive-truck t0 l0-1 l0-0 c0))`` -> ``(drive-truck t0 l0-1 l0-0 c0)``."""
    return "(" + _READ_BACK.match(action).group(1).strip() + ")"


def logistics_line(line: str, verbs: set[str]) -> str | None:
    """One Logistics line as a PDDL action, None when it is not an action line."""
    if line[0].isdigit():
        # PlanBench's reader indexes past the end of a short numbered line and fails there.
        if len(line) < 2 or (line[1].isdigit() and len(line) < 3):
            raise ExtractionError(f"cannot read the line {line!r}")
        if line[1] == ".":
            line = line[2:].replace(".", "")
        elif line[1].isdigit() and line[2] == ".":
            line = line[3:].replace(".", "")
    words = line.split()
    if not words:
        raise ExtractionError(f"cannot read the line {line!r}")
    if words[0] not in verbs:
        return None
    verb, objects = words[0], logistics_objects(line)
    position = 1 if verb in ("load", "unload") else 0
    if len(objects) <= position:
        raise ExtractionError(f"the line {line!r} names no vehicle")
    vehicle = objects[position]
    if "a" in vehicle:
        verb += "-airplane"
    elif "t" in vehicle:
        verb += "-truck"
    else:
        raise ExtractionError(f"the line {line!r} names no truck or airplane")
    if verb == "drive-truck" and len(objects) == 3:
        objects.append("c" + [c for c in objects[1] if c.isdigit()][0])
    return as_recorded("(" + " ".join([verb, *objects]) + ")")


def logistics_plan(reply: str, actions: Mapping[str, int]) -> list[str]:
    verbs = {a.lower().split("-")[0] for a in actions}
    plan = []
    for line in (raw.strip().lower() for raw in reply.split("\n")):
        if not line:
            continue
        action = logistics_line(line, verbs)
        if action is not None:
            plan.append(action)
    return plan


_GROUP = re.compile(r"\(([^()]*)\)")


def pddl_plan(reply: str, actions: Mapping[str, int]) -> list[str]:
    """PDDL actions written in a reply, in order (see the module's note on this rule)."""
    names = {a.lower() for a in actions}
    plan = []
    for inner in _GROUP.findall(reply.lower()):
        words = inner.split()
        if words and words[0] in names:
            plan.append("(" + " ".join(words) + ")")
    return plan


def tracked_actions(reply: str) -> str:
    """A state-tracking reply reduced to its actions: of each line with ``Action:``, the text
    after its first colon, one a line (PlanBench's ``cot`` reading)."""
    return "\n".join(line.split(":")[1].strip() for line in reply.split("\n")
                     if line.strip() and "Action:" in line)


def extract(reply: str, form: str, actions: Mapping[str, int], vocab: Vocabulary | None) -> list[str]:
    """The plan PlanBench reads from ``reply``: PDDL lines. Raises ExtractionError."""
    if form == "pddl":
        return pddl_plan(reply, actions)
    if vocab is None:
        raise ExtractionError("PlanBench reads natural-language plans only in Blocksworld and Logistics")
    if vocab.domain == "blocksworld":
        return blocksworld_plan(reply, actions, vocab)[0]
    return logistics_plan(reply, actions)
