"""BudgetedOracle: the only door between a planner and the world model.

It counts world-model queries (WMQ) under a named accounting policy, remembers every
transition it has executed, and writes every query and answer into the trace.

Policies:

``unique`` (default, as the paper's code counts)
    A WMQ is a distinct (state, action) transition that was actually executed. Asking
    for the same pair again is answered from memory for free; an action that is not
    valid in the state is rejected with a reason and not charged.
``strict``
    Every query is charged: repeats and rejected actions included.

Listing valid actions and testing the goal are always free.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterable
from dataclasses import dataclass

from qplan.core.defaults import DEFAULT_BUDGET
from qplan.core.errors import ActionSyntaxError, BudgetExhausted, InvalidAction
from qplan.core.records import Event, NoteEvent, Query, QueryEvent, Response, Trace
from qplan.core.world import TimedWorld, WorldModel, WorldView

POLICIES: tuple[str, ...] = ("unique", "strict")


@dataclass(frozen=True)
class Answer:
    """What a query returned: the next state itself (for the planner) and the recorded response."""

    action: str
    next_state: Hashable | None
    response: Response

    @property
    def error(self) -> str | None:
        return self.response.error

    @property
    def cached(self) -> bool:
        return self.response.cached

    @property
    def charged(self) -> bool:
        return self.response.charged

    @property
    def ok(self) -> bool:
        return self.response.ok


@dataclass
class Rollout:
    """A sequence of actions played from a start state, stopping at the first refusal.

    ``steps`` holds (action, resulting state) for every accepted action; ``failed_index``
    is the position of the refused action (None when all were accepted).
    """

    start: Hashable
    steps: list[tuple[str, Hashable]]
    failed_index: int | None = None
    failed_action: str | None = None
    error: str | None = None
    reached_goal: bool = False

    @property
    def final_state(self) -> Hashable:
        return self.steps[-1][1] if self.steps else self.start

    @property
    def actions(self) -> list[str]:
        return [a for a, _ in self.steps]


class BudgetedOracle:
    """Wraps a world model, counts WMQ and raises BudgetExhausted past ``budget``.

    The world itself stays private: planners read it through ``view`` (no transitions) and
    execute actions only through ``query`` and ``rollout``.

    ``budget=None`` means unlimited (used to check plans found outside the oracle, and to
    replay recorded runs whose counts went past the budget).
    """

    def __init__(
        self,
        world: WorldModel,
        budget: int | None = DEFAULT_BUDGET,
        policy: str = "unique",
        trace: Trace | None = None,
    ):
        if policy not in POLICIES:
            raise ValueError(f"unknown accounting policy {policy!r}; choose from {', '.join(POLICIES)}")
        # Every call to the world goes through one clock, the view's included (world_s).
        self._world = TimedWorld(world)
        self.view = WorldView(self._world)
        self.budget = budget
        self.policy = policy
        self.trace = trace if trace is not None else Trace()
        self.trace.accounting = policy
        self.trace.budget = budget
        self.wmq = 0
        self.invalid_queries = 0
        self.repeated_queries = 0
        self.goal_checks = 0  # goal tests asked through check_goal (charged; NoteEvents in the trace)
        self._memory: dict[tuple[Hashable, str], Hashable] = {}
        self._valid: dict[Hashable, frozenset[str]] = {}
        self._state_ids: dict[Hashable, int] = {}
        self._listeners: list[Callable[[Event], None]] = []
        self._asked_at = 0.0
        self.initial_state = world.initial_state()
        self.state_id(self.initial_state)

    # -- free operations -------------------------------------------------
    def valid_actions(self, state: Hashable) -> list[str]:
        return list(self._world.valid_actions(state))

    def is_goal(self, state: Hashable) -> bool:
        return self._world.is_goal(state)

    def unmet_goals(self, state: Hashable) -> list[str]:
        return self._world.unmet_goals(state)

    @property
    def world_s(self) -> float:
        """Seconds spent inside the world model so far (queries, free tests and descriptions)."""
        return self._world.seconds

    @property
    def remaining(self) -> int | None:
        return None if self.budget is None else self.budget - self.wmq

    def known(self, state: Hashable, action: str) -> bool:
        """Whether (state, action) was already executed, so asking again is free under ``unique``."""
        try:
            canonical = self._world.parse_action(action)
        except ActionSyntaxError:
            return False
        return (state, canonical) in self._memory

    def state_id(self, state: Hashable) -> int:
        sid = self._state_ids.get(state)
        if sid is None:
            sid = len(self._state_ids)
            self._state_ids[state] = sid
            self.trace.states.append(self._world.state_facts(state))
        return sid

    def subscribe(self, listener: Callable[[Event], None]) -> None:
        """Call ``listener`` with every event as it is recorded (live displays)."""
        self._listeners.append(listener)

    def note(self, text: str, **data: object) -> None:
        self._record(NoteEvent(text=text, data=data))

    def record(self, event: Event) -> None:
        """Add a planner's own event (an LLM call, say) to the trace."""
        self._record(event)

    # -- charged operations ------------------------------------------------
    def check_goal(self, state: Hashable) -> bool:
        """The goal test asked as a question to the world (AutoToS's unit tests and plan
        checks ask it so): one WMQ, charged once per state under ``unique``, every time
        under ``strict``. ``is_goal`` stays free for the planners that use it as a filter."""
        seen = ("goal?", state) in self._memory
        if seen:
            self.repeated_queries += 1
        charged = not seen or self.policy == "strict"
        if charged:
            self._charge()
        answer = self._world.is_goal(state)
        self._memory[("goal?", state)] = answer
        self.goal_checks += 1
        self.note("goal check", state_id=self.state_id(state), goal=answer, charged=charged, wmq_after=self.wmq)
        return answer

    def query(self, state: Hashable, action: str) -> Answer:
        """Ask the world model what ``action`` does in ``state``.

        Raises BudgetExhausted, without executing anything, when the query would be
        charged and the budget is already spent.
        """
        self._asked_at = self._world.seconds
        try:
            canonical = self._world.parse_action(action)
        except ActionSyntaxError as exc:
            return self._refuse(state, action.strip(), str(exc))

        key = (state, canonical)
        if key in self._memory:
            self.repeated_queries += 1
            charged = self.policy == "strict"
            if charged:
                self._charge()
            return self._answer(state, canonical, self._memory[key], None, cached=True, charged=charged)

        if canonical not in self._valid_set(state):
            return self._refuse(state, canonical, self._reason(state, canonical))
        self._check_budget()
        next_state = self._world.step(state, canonical)
        self._charge()
        self._memory[key] = next_state
        return self._answer(state, canonical, next_state, None, cached=False, charged=True)

    def rollout(self, actions: Iterable[str], start: Hashable | None = None) -> Rollout:
        """Play ``actions`` from ``start`` (default: the initial state) until one is refused."""
        state = self.initial_state if start is None else start
        result = Rollout(start=state, steps=[])
        for index, action in enumerate(actions):
            answer = self.query(state, action)
            if not answer.ok:
                result.failed_index = index
                result.failed_action = answer.action
                result.error = answer.error
                break
            state = answer.next_state
            result.steps.append((answer.action, state))
        result.reached_goal = result.failed_index is None and self._world.is_goal(state)
        return result

    # -- internals ----------------------------------------------------------
    def _valid_set(self, state: Hashable) -> frozenset[str]:
        valid = self._valid.get(state)
        if valid is None:
            valid = frozenset(self._world.valid_actions(state))
            self._valid[state] = valid
        return valid

    def _reason(self, state: Hashable, action: str) -> str:
        # The world model explains a refusal by raising before it executes anything.
        try:
            self._world.step(state, action)
        except InvalidAction as exc:
            return str(exc)
        return f"{action} is not among the valid actions of this state"

    def _check_budget(self) -> None:
        if self.budget is not None and self.wmq >= self.budget:
            raise BudgetExhausted(self.budget)

    def _charge(self) -> None:
        self._check_budget()
        self.wmq += 1

    def _refuse(self, state: Hashable, action: str, reason: str) -> Answer:
        self.invalid_queries += 1
        charged = self.policy == "strict"
        if charged:
            self._charge()
        return self._answer(state, action, None, reason, cached=False, charged=charged)

    def _answer(
        self,
        state: Hashable,
        action: str,
        next_state: Hashable | None,
        error: str | None,
        cached: bool,
        charged: bool,
    ) -> Answer:
        response = Response(
            next_state_id=None if next_state is None else self.state_id(next_state),
            error=error,
            cached=cached,
            charged=charged,
        )
        query = Query(state_id=self.state_id(state), action=action)
        latency = None if cached else round(self._world.seconds - self._asked_at, 6)
        self._record(QueryEvent(query=query, response=response, wmq_after=self.wmq, latency_s=latency))
        return Answer(action=action, next_state=next_state, response=response)

    def _record(self, event: Event) -> None:
        self.trace.events.append(event)
        for listener in self._listeners:
            listener(event)
