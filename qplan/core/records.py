"""Pydantic records: what a run asked, what the world answered, and what it cost.

Everything a run measured lives here, so results can be written as JSON lines,
read back and summarised without re-running anything.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator

from qplan.core.defaults import DEFAULT_BUDGET
from qplan.core.settings import RunConfig

Status = Literal["solved", "budget_exhausted", "step_limit", "no_plan", "context_exhausted", "error"]


class Record(BaseModel):
    model_config = ConfigDict(extra="forbid")


class Query(Record):
    """One question to the world model: what happens if ``action`` is taken in state ``state_id``."""

    state_id: int
    action: str


class Response(Record):
    """The world model's answer to a query.

    ``cached`` is true when the oracle answered from its memory of an earlier identical
    query; ``charged`` says whether the query counted against the budget.
    """

    next_state_id: int | None = None
    error: str | None = None
    cached: bool = False
    charged: bool = False

    @property
    def ok(self) -> bool:
        return self.error is None


class QueryEvent(Record):
    kind: Literal["query"] = "query"
    query: Query
    response: Response
    wmq_after: int
    # Seconds the world model took to answer (None: answered from the oracle's memory).
    latency_s: float | None = None


class LLMCallEvent(Record):
    """One call to a language model (filled in by the LLM layer)."""

    kind: Literal["llm"] = "llm"
    model: str
    purpose: str = ""
    step: int | None = None
    attempt: int = 0  # 0 for the first ask of a decision, 1.. for format re-prompts
    messages: list[dict[str, str]] = Field(default_factory=list)
    text: str = ""
    prompt_tokens: int = 0
    completion_tokens: int = 0
    cost_usd: float | None = None
    latency_s: float = 0.0
    cached: bool = False


class NoteEvent(Record):
    """A planner's remark worth keeping in the trace (a search's statistics, a stop reason)."""

    kind: Literal["note"] = "note"
    text: str
    data: dict[str, object] = Field(default_factory=dict)


class StepEvent(Record):
    """One decision of a planner: what it proposed, what the world made of it.

    For Boomerang ``proposal`` is the whole action sequence and ``failed_index`` the first
    action the world refused; search planners record the actions proposed for one state.
    """

    kind: Literal["step"] = "step"
    index: int
    proposal: list[str] = Field(default_factory=list)
    executed: list[str] = Field(default_factory=list)
    failed_index: int | None = None
    feedback: str | None = None
    reached_goal: bool = False
    data: dict[str, object] = Field(default_factory=dict)


Event = Annotated[QueryEvent | LLMCallEvent | NoteEvent | StepEvent, Field(discriminator="kind")]


class Trace(Record):
    """Ordered events of one run, with the states they refer to.

    States are stored once in ``states`` (as sorted fact lists) and referred to by index,
    so a trace stays small even when the same state is queried many times.
    """

    problem: str = ""
    domain: str = ""
    planner: str = ""
    model: str | None = None
    run_id: str | None = None
    accounting: str = "unique"
    budget: int | None = None
    config: RunConfig | None = None  # how the run was made (enough to run it again), and how it ended
    states: list[list[str]] = Field(default_factory=list)
    events: list[Event] = Field(default_factory=list)

    @field_validator("config", mode="before")
    @classmethod
    def _empty_config(cls, value):
        return None if value == {} else value  # traces that did not record their run

    def queries(self) -> list[QueryEvent]:
        return [e for e in self.events if isinstance(e, QueryEvent)]


class SearchStats(Record):
    """Counts reported by a classical search (Fast Downward's own numbers)."""

    expanded: int
    generated: int
    evaluated: int
    search_time_s: float | None = None


class RunResult(Record):
    """The outcome of one planner on one problem with one seed."""

    problem: str
    problem_path: str | None = None
    domain: str
    planner: str
    model: str | None = None
    success: bool
    status: Status
    plan: list[str] = Field(default_factory=list)
    wmq: int = 0
    budget: int | None = DEFAULT_BUDGET
    plan_length: int = 0
    plan_cost: int | None = None  # total action cost (= length in unit-cost domains); WMQ stays a count
    optimal_length: int | None = None
    llm_calls: int = 0
    prompt_tokens: int = 0
    completion_tokens: int = 0
    cost_usd: float | None = None
    wall_s: float = 0.0
    seed: int = 0
    accounting: str = "unique"
    error: str | None = None
    failure_mode: str | None = None  # e.g. invalid_action, goal_not_reached, unparseable, cycle
    steps: int = 0
    format_retries: int = 0
    search_stats: SearchStats | None = None
    invalid_queries: int = 0
    repeated_queries: int = 0
    qplan_version: str = ""
    # What makes runs comparable, kept in every row so a run folder can be checked from its
    # results alone (older rows lack them: None).
    problem_sha256: str | None = None
    max_steps: int | None = None
    planner_options: dict[str, object] | None = None
    world_model: str | None = None  # pddlgym, sas (Fast Downward's grounding) or cooking
    run_id: str | None = None  # the trace's run id and the call log's run id
    trace_file: str | None = None  # the trace, relative to the run folder (bench) or as written
    # Where the run's time went: inside the world model (every query, test and description)
    # and waiting for the language model (None in rows written before they were measured).
    world_s: float | None = None
    llm_s: float | None = None

    @property
    def optimal(self) -> bool:
        return self.success and self.optimal_length is not None and self.plan_length == self.optimal_length
