"""The world-model protocol, and the read-only view of a world that planners get.

A planner never holds a world model: it asks the budgeted oracle for transitions and reads
descriptions through :class:`WorldView`, which has no way to execute an action.
"""

from collections.abc import Hashable, Sequence
from time import perf_counter
from typing import Protocol, runtime_checkable

State = Hashable


@runtime_checkable
class WorldModel(Protocol):
    """A deterministic world: states are hashable values, actions are canonical strings.

    ``step`` raises :class:`qplan.core.errors.InvalidAction` with a readable reason
    when the action cannot be executed in the state.
    """

    name: str
    #: how states and goals are worded ("blocksworld", "logistics", "cooking", "generic", ...);
    #: planners pick domain-specific examples by it.
    style: str

    def initial_state(self) -> State: ...

    def is_goal(self, state: State) -> bool: ...

    def valid_actions(self, state: State) -> Sequence[str]: ...

    def step(self, state: State, action: str) -> State: ...

    def parse_action(self, text: str) -> str:
        """Canonical form of an action written by a user or a model; raises ActionSyntaxError."""
        ...

    def find_actions(self, text: str) -> list[str]:
        """The actions written in a piece of free text (a model's answer), in order."""
        ...

    def action_names(self) -> list[str]:
        """The names of the world's action schemas."""
        ...

    def objects(self) -> list[str]:
        """Every object the problem names, sorted."""
        ...

    def paper_action_form(self, action: str) -> str:
        """How the paper's prompts spelled a canonical action (pddlgym's ``stack(a:default,b:default)``)."""
        ...

    def state_facts(self, state: State) -> list[str]:
        """A sorted list of facts describing the state, for traces and hashing."""
        ...

    def goal_facts(self) -> list[str]:
        """Every fact the goal asks for."""
        ...

    def unmet_goals(self, state: State) -> list[str]:
        """Goal facts that do not hold in the state."""
        ...

    def describe_state(self, state: State) -> str:
        """Deterministic natural-language description of a state."""
        ...

    def describe_goal(self) -> str:
        """Deterministic natural-language description of the goal."""
        ...

    def describe_domain(self, variant: str = "") -> str:
        """What the world is and how actions are written, for a model's prompt."""
        ...


class WorldView:
    """What a planner may read of a world: descriptions, facts and action syntax, no ``step``.

    Validity, transitions and the goal test go through the oracle, which counts them.
    """

    __slots__ = ("_world",)

    def __init__(self, world: WorldModel):
        self._world = world

    @property
    def name(self) -> str:
        return self._world.name

    @property
    def style(self) -> str:
        return self._world.style

    def describe_domain(self, variant: str = "") -> str:
        return self._world.describe_domain(variant)

    def describe_state(self, state: State) -> str:
        return self._world.describe_state(state)

    def describe_goal(self) -> str:
        return self._world.describe_goal()

    def state_facts(self, state: State) -> list[str]:
        return self._world.state_facts(state)

    def goal_facts(self) -> list[str]:
        return self._world.goal_facts()

    def objects(self) -> list[str]:
        return self._world.objects()

    def action_names(self) -> list[str]:
        return self._world.action_names()

    def find_actions(self, text: str) -> list[str]:
        return self._world.find_actions(text)

    def paper_action_form(self, action: str) -> str:
        return self._world.paper_action_form(action)


class TimedWorld:
    """A world model that adds up the time spent inside it (``seconds``) and counts the calls.

    The oracle and the view read the world through one of these, so a run knows its time in
    the world model (``world_s``) beside its time in the language model (``llm_s``): for a
    simulator or a served world every query costs real time, and WMQ saved is time saved.
    """

    __slots__ = ("world", "seconds", "calls", "name", "style")

    def __init__(self, world: WorldModel):
        self.world = world
        self.seconds = 0.0
        self.calls = 0
        self.name = getattr(world, "name", type(world).__name__)
        self.style = getattr(world, "style", "generic")  # test doubles may leave it out

    def _timed(self, method: str, *args):
        started = perf_counter()
        try:
            return getattr(self.world, method)(*args)
        finally:
            self.seconds += perf_counter() - started
            self.calls += 1

    def initial_state(self) -> State:
        return self._timed("initial_state")

    def is_goal(self, state: State) -> bool:
        return self._timed("is_goal", state)

    def valid_actions(self, state: State) -> Sequence[str]:
        return self._timed("valid_actions", state)

    def step(self, state: State, action: str) -> State:
        return self._timed("step", state, action)

    def parse_action(self, text: str) -> str:
        return self._timed("parse_action", text)

    def find_actions(self, text: str) -> list[str]:
        return self._timed("find_actions", text)

    def action_names(self) -> list[str]:
        return self._timed("action_names")

    def objects(self) -> list[str]:
        return self._timed("objects")

    def paper_action_form(self, action: str) -> str:
        return self._timed("paper_action_form", action)

    def state_facts(self, state: State) -> list[str]:
        return self._timed("state_facts", state)

    def goal_facts(self) -> list[str]:
        return self._timed("goal_facts")

    def unmet_goals(self, state: State) -> list[str]:
        return self._timed("unmet_goals", state)

    def describe_state(self, state: State) -> str:
        return self._timed("describe_state", state)

    def describe_goal(self) -> str:
        return self._timed("describe_goal")

    def describe_domain(self, variant: str = "") -> str:
        return self._timed("describe_domain", variant)
