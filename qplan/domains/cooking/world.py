"""The cooking world model: actions, their preconditions and effects, goals and text.

Actions are English sentences, exactly as a planner must write them ("Pick up patty1 from
stove1 using robot1", "Do nothing"); reading them ignores case and extra spaces. Every
action takes one time step: after its effects, running cooking timers advance, then the goal
is checked.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

from qplan.core.errors import ActionSyntaxError, InvalidAction
from qplan.domains.cooking.state import COOKABLE, CUTTABLE, CookingState, kind, readable

DESCRIPTION = Path(__file__).resolve().parents[1] / "descriptions" / "cooking.txt"
_N = r"([a-z]+\d+)"
TEMPLATES = [  # (name, regex, canonical form)
    ("move", rf"move {_N} from {_N} to {_N}", "Move {0} from {1} to {2}"),
    ("pick", rf"pick up {_N} from {_N} using {_N}", "Pick up {0} from {1} using {2}"),
    ("place", rf"place {_N} on {_N} using {_N}", "Place {0} on {1} using {2}"),
    ("stack", rf"stack {_N} on top of {_N} using {_N}", "Stack {0} on top of {1} using {2}"),
    ("unstack", rf"unstack {_N} from {_N} using {_N}", "Unstack {0} from {1} using {2}"),
    ("cook", rf"cook {_N} on {_N} using {_N}", "Cook {0} on {1} using {2}"),
    ("cut", rf"cut {_N} on {_N} using {_N}", "Cut {0} on {1} using {2}"),
    ("wait", r"do nothing", "Do nothing"),
]
_COMPILED = [(name, re.compile(pattern, re.I), form) for name, pattern, form in TEMPLATES]
_ANYWHERE = re.compile("|".join(f"(?:{p})" for _, p, _ in TEMPLATES).replace("(", "(?:").replace("(?:?:", "(?:"),
                       re.I)


@dataclass(frozen=True)
class Fact:
    """A goal fact over placeholders: ``("cooked", "patty#1")``, ``("atop", "topbun#1", "patty#1")``,
    ``("on", "bottombun#1", "table#1")``. A placeholder is a type, '#', and a tag."""

    predicate: str
    args: tuple[str, ...]


@dataclass
class CookingTask:
    name: str
    family: str
    text: str
    stations: list[str]
    items: dict[str, list[str]]  # station -> items bottom first
    robot_at: str
    goal: list[Fact]
    goal_text: str
    cooked: list[str] = field(default_factory=list)  # items that start cooked
    robot: str = "robot1"


def normalise(text: str) -> str:
    return " ".join(text.strip().rstrip(".").split()).lower()


class CookingWorld:
    name = "cooking"

    def __init__(self, task: CookingTask):
        self.task = task
        stacks = tuple((s, tuple(task.items.get(s, ()))) for s in sorted(task.stations))
        start = CookingState(robot=task.robot, at=task.robot_at, holding=None, stacks=stacks)
        for item in sorted(task.cooked):
            start = start.with_timer(item, "", 4)
        self._start = start
        self._objects = set(task.stations) | {i for items in task.items.values() for i in items} | {task.robot}
        self._by_type: dict[str, list[str]] = {}
        for obj in sorted(self._objects):
            self._by_type.setdefault(kind(obj), []).append(obj)
        self._last_valid: tuple[CookingState | None, tuple[str, ...], frozenset[str]] = (None, (), frozenset())
        self._parsed: dict[str, tuple[str, tuple[str, ...]]] = {}

    # -- WorldModel protocol --------------------------------------------------------
    def initial_state(self) -> CookingState:
        return self._start

    def is_goal(self, state: CookingState) -> bool:
        return self._binding(state) is not None

    def goal_facts(self) -> list[str]:
        return [f"{f.predicate}({','.join(f.args)})" for f in self.task.goal]

    def unmet_goals(self, state: CookingState) -> list[str]:
        if self.is_goal(state):
            return []
        best = self._best_partial(state)
        return [f"{f.predicate}({','.join(f.args)})" for f in self.task.goal if not self.holds(state, f, best)]

    def valid_actions(self, state: CookingState) -> Sequence[str]:
        return self._remembered(state)[1]

    def _remembered(self, state: CookingState) -> tuple[CookingState | None, tuple[str, ...], frozenset[str]]:
        """The valid actions of ``state``, kept for the last state asked about: a search asks
        for them just before it steps with each."""
        remembered = self._last_valid
        if remembered[0] is not state and remembered[0] != state:
            actions = self._valid_actions(state)
            remembered = (state, actions, frozenset(actions))
            self._last_valid = remembered
        return remembered

    def _valid_actions(self, state: CookingState) -> tuple[str, ...]:
        out: list[str] = []
        robot, here = state.robot, state.at
        for station, _ in state.stacks:
            if station != here:
                out.append(f"Move {robot} from {here} to {station}")
        stack = state.stack(here)
        if state.holding is None:
            if len(stack) == 1:
                item = stack[0]
                out.append(f"Pick up {item} from {here} using {robot}")
                if kind(here) == "stove" and kind(item) in COOKABLE and not state.cooking(item):
                    out.append(f"Cook {item} on {here} using {robot}")
                if kind(here) == "board" and kind(item) in CUTTABLE:
                    out.append(f"Cut {item} on {here} using {robot}")
            if len(stack) >= 2:
                out.append(f"Unstack {stack[-1]} from {stack[-2]} using {robot}")
        else:
            if not stack:
                out.append(f"Place {state.holding} on {here} using {robot}")
            else:
                out.append(f"Stack {state.holding} on top of {stack[-1]} using {robot}")
        out.append("Do nothing")
        return tuple(sorted(out))

    def parse_action(self, text: str) -> str:
        cleaned = normalise(text)
        for _, pattern, form in _COMPILED:
            match = pattern.fullmatch(cleaned)
            if match:
                return form.format(*match.groups())
        raise ActionSyntaxError(f"cannot read {text.strip()!r} as a cooking action")

    def step(self, state: CookingState, action: str) -> CookingState:
        if action not in self._remembered(state)[2]:
            raise InvalidAction(self._why(state, action))
        name, args = self._split(action)
        if name == "move":
            state = state.but(at=args[2])
        elif name == "pick":
            state = state.with_stack(args[1], (), holding=args[0])
        elif name == "place":
            state = state.with_stack(args[1], (args[0],), holding=None)
        elif name == "stack":
            station = state.station_of(args[1])
            state = state.with_stack(station, state.stack(station) + (args[0],), holding=None)
        elif name == "unstack":
            station = state.station_of(args[0])
            state = state.with_stack(station, state.stack(station)[:-1], holding=args[0])
        elif name == "cook":
            if not state.cooked(args[0]):
                state = state.with_timer(args[0], args[1], 0)
        elif name == "cut":
            state = state.with_cut(args[0])
        return state.tick()

    def state_facts(self, state: CookingState) -> list[str]:
        facts = [f"at({state.robot},{state.at})"]
        facts.append(f"holding({state.robot},{state.holding})" if state.holding else f"handempty({state.robot})")
        for station, items in state.stacks:
            if not items:
                facts.append(f"empty({station})")
            for index, item in enumerate(items):
                facts.append(f"on({item},{station})" if index == 0 else f"atop({item},{items[index - 1]})")
        for item, stove, steps in state.timers:
            facts.append(f"cooked({item})" if steps >= 4 else f"cooking({item},{stove},{steps})")
        facts += [f"cuts({item},{n})" for item, n in state.cuts]
        return sorted(facts)

    def describe_state(self, state: CookingState) -> str:
        blocks = []
        for station, items in state.stacks:
            lines = [f"{station} is a {readable(kind(station))}."]
            lines.append(f"{state.robot} is at {station}." if state.at == station else f"{station} is vacant.")
            if not items:
                lines.append(f"{station} is empty.")
            blocks.append(" ".join(lines))
        for item in state.items():
            lines = [f"{item} is a {readable(kind(item))}."]
            station = state.station_of(item)
            if item == state.holding:
                lines.append(f"{state.robot} is holding {item}.")
            elif state.below(item) is None:
                lines.append(f"{item} is directly on top of {station}.")
            else:
                lines.append(f"{item} is on top of {state.below(item)}.")
            if station is not None:
                lines.append(f"{item} is clear." if state.clear(item) else f"{item} has something on top of it.")
            if state.cooked(item):
                lines.append(f"{item} is cooked.")
            elif state.cooking(item):
                lines.append(f"{item} is cooking.")
            if state.is_cut(item):
                lines.append(f"{item} is cut.")
            elif state.cut_count(item):
                lines.append(f"{item} has been cut {state.cut_count(item)} of 3 times.")
            blocks.append(" ".join(lines))
        blocks.append(f"{state.robot} is holding nothing." if state.holding is None
                      else f"{state.robot} is holding {state.holding}.")
        return "\n".join(blocks)

    def describe_goal(self) -> str:
        return self.task.goal_text

    def describe_domain(self, variant: str = "") -> str:
        return DESCRIPTION.read_text().strip() + "\n\nThe task: " + self.task.text

    style = "cooking"

    def objects(self) -> list[str]:
        return sorted(self._objects)

    def paper_action_form(self, action: str) -> str:
        return action  # the paper's Robotouille prompts wrote actions as these sentences

    def action_names(self) -> list[str]:
        return [name for name, _, _ in TEMPLATES]

    def find_actions(self, text: str) -> list[str]:
        """Every action sentence in a piece of text, in order, canonical."""
        found = []
        for match in _ANYWHERE.finditer(" ".join(text.split())):
            try:
                found.append(self.parse_action(match.group(0)))
            except ActionSyntaxError:
                continue
        return found

    # -- helpers -----------------------------------------------------------------------
    def _split(self, action: str) -> tuple[str, tuple[str, ...]]:
        found = self._parsed.get(action)
        if found is not None:
            return found
        for name, pattern, _ in _COMPILED:
            match = pattern.fullmatch(action.lower())
            if match:
                if len(self._parsed) < 10_000:
                    self._parsed[action] = (name, match.groups())
                return name, match.groups()
        raise ActionSyntaxError(f"cannot read {action!r} as a cooking action")

    def _why(self, state: CookingState, action: str) -> str:
        name, args = self._split(action)
        unknown = [a for a in args if a not in self._objects]
        if unknown:
            return f"{action}: there is no {unknown[0]}"
        return f"{action} is not possible now; the valid actions are listed with the state"

    def _types(self) -> dict[str, list[str]]:
        return self._by_type

    def holds(self, state: CookingState, fact: Fact, binding: dict[str, str]) -> bool:
        args = [binding.get(a) for a in fact.args]
        if None in args:
            return False
        if fact.predicate == "cooked":
            return state.cooked(args[0])
        if fact.predicate == "cut":
            return state.is_cut(args[0])
        if fact.predicate == "atop":
            return state.below(args[0]) == args[1] and args[0] != state.holding
        if fact.predicate == "on":
            return state.stack(args[1])[:1] == (args[0],) if args[1] in dict(state.stacks) else False
        raise ValueError(f"unknown goal predicate {fact.predicate}")

    def _placeholders(self) -> list[str]:
        seen: list[str] = []
        for fact in self.task.goal:
            for arg in fact.args:
                if arg not in seen:
                    seen.append(arg)
        return seen

    def _binding(self, state: CookingState) -> dict[str, str] | None:
        """A binding of placeholders to distinct objects of their type that makes the goal true."""
        types = self._types()
        holes = self._placeholders()

        def extend(index: int, binding: dict[str, str]) -> dict[str, str] | None:
            if index == len(holes):
                return binding
            hole = holes[index]
            for obj in types.get(hole.split("#")[0], []):
                if obj in binding.values():
                    continue
                trial = {**binding, hole: obj}
                # Check every fact whose placeholders are all bound, to prune early.
                if all(self.holds(state, f, trial) for f in self.task.goal if all(a in trial for a in f.args)):
                    found = extend(index + 1, trial)
                    if found is not None:
                        return found
            return None

        return extend(0, {})

    def bindings(self):
        """Every binding of the goal's placeholders to distinct objects of their types."""
        for binding in self._all_bindings:
            yield dict(binding)

    @cached_property
    def _all_bindings(self) -> tuple[dict[str, str], ...]:
        # The objects never change, so neither do the bindings; the search asks for them per state.
        types = self._types()
        holes = self._placeholders()
        return tuple(dict(zip(holes, choice, strict=True))
                     for choice in itertools.product(*(types.get(h.split("#")[0], []) for h in holes))
                     if len(set(choice)) == len(choice))

    def _best_partial(self, state: CookingState) -> dict[str, str]:
        """The binding that satisfies the most goal facts, to say which are unmet."""
        return max(self.bindings(), key=lambda b: sum(self.holds(state, f, b) for f in self.task.goal), default={})
