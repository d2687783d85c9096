"""The planner contract: what every planner receives, declares and returns.

A planner declares its options (a pydantic model: defaults once, validation, help text) and
its capabilities (whether it needs a model, which kinds of problem it reads). ``solve``
checks the task against them once, then runs the planner's own ``search``. The planner sees
the world only through ``task.oracle`` (counted transitions, free validity and goal tests)
and ``task.view`` (descriptions, no transitions).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, ClassVar

from pydantic import BaseModel, ConfigDict, ValidationError

from qplan.core.defaults import DEFAULT_MAX_STEPS
from qplan.core.errors import BudgetExhausted, ContextExhaustedError, UsageError
from qplan.core.oracle import BudgetedOracle
from qplan.core.order import ActionOrder
from qplan.core.problem import ProblemInfo
from qplan.core.records import SearchStats, Status
from qplan.core.world import WorldView

if TYPE_CHECKING:  # the LLM layer loads litellm; planners that need no model never import it
    from qplan.llm.client import LLMClient

# "world": a world model from a plugin or a server, known only through the protocol.
PROBLEM_KINDS = frozenset({"pddl", "cooking", "world"})
PROFILES = ("default", "paper")
# The planners whose code the paper published, and so the only ones with a paper profile.
PAPER_PLANNERS = ("boomerang", "toi-bfs", "toi-dfs", "react")


class PlannerOptions(BaseModel):
    """Base of every planner's options; unknown keys are refused."""

    model_config = ConfigDict(extra="forbid", frozen=True)


@dataclass
class PlanningTask:
    """One problem to solve: its record, the oracle, and the model for planners that need one."""

    problem: ProblemInfo
    oracle: BudgetedOracle
    seed: int = 0
    max_steps: int = DEFAULT_MAX_STEPS
    model: str | None = None
    llm: LLMClient | None = None
    # The order in which a state's actions are offered when several are taken without asking
    # the model (ToI's skip rule); sorted unless the run is given another source.
    action_order: ActionOrder = field(default_factory=ActionOrder)
    deadline: float | None = None  # time.monotonic() by which the run must end (--deadline)

    @property
    def view(self) -> WorldView:
        return self.oracle.view


@dataclass
class Outcome:
    """What a planner found. ``status`` is the planner's own stop reason; the runner
    decides success by replaying ``plan`` and comparing WMQ with the budget.

    ``external_wmq`` is set by planners that search outside the oracle (Fast Downward):
    their query count comes from the search itself.
    """

    status: Status
    plan: list[str] = field(default_factory=list)
    external_wmq: int | None = None
    search_stats: SearchStats | None = None
    error: str | None = None
    failure_mode: str | None = None
    steps: int = 0
    format_retries: int = 0


@dataclass
class Progress:
    """Where a search is, kept so that a run stopped by the budget still reports it."""

    step: int = 0  # index of the current decision
    format_retries: int = 0


def unknown_option(planner: str, key: str, known) -> UsageError:
    valid = f"valid: {', '.join(sorted(known))}" if known else "it takes no options"
    return UsageError(f"unknown option {key!r} for planner {planner}; {valid}")


def parse_options(cls: type[PlannerOptions], values: Mapping[str, object] | None, planner: str) -> PlannerOptions:
    """Validate ``-o key=value`` options (strings from the command line are converted)."""
    values = dict(values or {})
    unknown = sorted(k for k in values if k not in cls.model_fields)
    if unknown:
        raise unknown_option(planner, unknown[0], cls.model_fields)
    try:
        return cls.model_validate(values)
    except ValidationError as exc:
        first = exc.errors()[0]
        key = ".".join(str(p) for p in first["loc"]) or "options"
        raise UsageError(f"planner {planner} option {key}={values.get(key)!r}: {first['msg']}") from None


def with_profile(planner: Planner, options: Mapping[str, object] | None) -> dict[str, object]:
    """``options`` with the chosen profile's values filled in where not given explicitly."""
    values = dict(options or {})
    profile = str(values.get("profile", "default") or "default").strip().lower()
    if profile not in PROFILES:
        raise UsageError(f"unknown profile {profile!r}; choose from {', '.join(PROFILES)}")
    if planner.paper_profile is None:
        if profile != "default":
            raise UsageError(f"planner {planner.name} has no {profile} profile; it exists for "
                             f"{', '.join(PAPER_PLANNERS)}, whose code the paper published")
        values.pop("profile", None)
        return values
    if profile == "paper":
        values = {**planner.paper_profile, **values}
    if "profile" in values:
        values["profile"] = profile
    return values


class Planner(ABC):
    """A planner is built once per run from its options and asked to ``solve`` one task."""

    Options: ClassVar[type[PlannerOptions]] = PlannerOptions
    needs_model: ClassVar[bool] = False
    problem_kinds: ClassVar[frozenset[str]] = PROBLEM_KINDS
    #: the option values with which the planner behaves as the paper's published code did
    #: (``-o profile=paper``); None for a planner the paper published no code of.
    paper_profile: ClassVar[Mapping[str, object] | None] = None

    def __init__(self, name: str, options: Mapping[str, object] | None = None):
        self.name = name
        self.opts = parse_options(self.Options, with_profile(self, options), name)
        self.progress = Progress()

    def kinds(self) -> frozenset[str]:
        """The problem kinds this planner reads with these options."""
        return self.problem_kinds

    def cannot_run(self, kind: str | None, model: str | None, where: str = "this problem") -> str | None:
        """Why this planner cannot run on ``where``, a problem of ``kind`` (None: not known
        yet), with ``model``; None when it can. The one capability check: runs, ``qplan
        solve`` and ``qplan bench`` all ask it."""
        if self.needs_model and not model:
            return f"planner {self.name} needs a model: pass --model (local/gemma3-270m works offline)"
        if kind is not None and kind not in self.kinds():
            return self.kind_refusal(kind, where)
        return None

    def kind_refusal(self, kind: str, where: str) -> str:
        return f"planner {self.name} reads only {', '.join(sorted(self.kinds()))} problems; {where} is a {kind} task"

    def solve(self, task: PlanningTask) -> Outcome:
        reason = self.cannot_run(task.problem.kind, task.model, task.problem.key)
        if reason is None and self.needs_model and task.llm is None:
            reason = f"planner {self.name} was given no language model client"
        if reason:
            raise UsageError(reason)
        self.progress = Progress()
        try:
            outcome = self.search(task)
        except BudgetExhausted as exc:
            outcome = Outcome(status="budget_exhausted", error=str(exc), failure_mode="budget_exhausted",
                              steps=self.progress.step + 1)
        except ContextExhaustedError as exc:
            outcome = Outcome(status="context_exhausted", error=str(exc), failure_mode="context_exhausted",
                              steps=self.progress.step)
        outcome.format_retries = self.progress.format_retries
        return outcome

    @abstractmethod
    def search(self, task: PlanningTask) -> Outcome:
        """The planner's own search; raises BudgetExhausted when the oracle says so."""
