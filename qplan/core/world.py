"""The protocol every world model implements (PDDL via pddlgym, the cooking simulator, ...)."""

from collections.abc import Hashable, Sequence
from typing import Protocol, runtime_checkable

State = Hashable


@runtime_checkable
class WorldModel(Protocol):
    """A deterministic world: states are hashable values, actions are canonical strings.

    ``step`` raises :class:`qplan.core.errors.InvalidAction` with a readable reason
    when the action cannot be executed in the state.
    """

    name: str

    def initial_state(self) -> State: ...

    def is_goal(self, state: State) -> bool: ...

    def valid_actions(self, state: State) -> Sequence[str]: ...

    def step(self, state: State, action: str) -> State: ...

    def parse_action(self, text: str) -> str:
        """Canonical form of an action written by a user or a model; raises ActionSyntaxError."""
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
