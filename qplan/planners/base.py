"""What every planner receives and returns."""

from __future__ import annotations

import random
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import ClassVar

from qplan.core.oracle import BudgetedOracle
from qplan.core.records import SearchStats, Status
from qplan.domains.load import LoadedProblem


@dataclass
class PlanningTask:
    """One problem to solve, with the oracle that is the planner's only view of the world."""

    problem: LoadedProblem
    oracle: BudgetedOracle
    seed: int = 0
    max_steps: int = 20
    model: str | None = None
    llm: object | None = None  # qplan.llm.client.LLMClient for planners that need a model
    rng: random.Random = field(default_factory=random.Random)
    deadline: float | None = None  # time.monotonic() by which the run must end (--deadline)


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


class Planner(ABC):
    """A planner is built once per run from its registry options and asked to ``solve``."""

    needs_model: ClassVar[bool] = False

    def __init__(self, name: str, **options: object):
        self.name = name
        self.options = options

    @abstractmethod
    def solve(self, task: PlanningTask) -> Outcome: ...
