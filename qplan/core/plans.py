"""Checking a plan against a world model: the one place that decides whether a plan works."""

from __future__ import annotations

from pydantic import BaseModel

from qplan.core.oracle import BudgetedOracle
from qplan.core.world import WorldModel


class PlanVerdict(BaseModel):
    """``valid`` means every action applied and the goal holds at the end.

    ``failed_step`` is 1-based; ``unmet_goals`` is filled when all actions applied but
    the goal does not hold.
    """

    valid: bool
    steps: int
    executed: int
    failed_step: int | None = None
    failed_action: str | None = None
    reason: str | None = None
    unmet_goals: list[str] = []

    def summary(self) -> str:
        if self.valid:
            return f"valid: the {self.steps}-step plan reaches the goal"
        if self.failed_step is not None:
            return f"invalid: step {self.failed_step} {self.failed_action}: {self.reason}"
        return f"invalid: goal not reached after {self.executed} steps; unmet: {', '.join(self.unmet_goals)}"


def check_plan(world: WorldModel, actions: list[str]) -> PlanVerdict:
    """Play ``actions`` from the initial state through an unbudgeted oracle of its own."""
    rollout = BudgetedOracle(world, budget=None).rollout(actions)
    if rollout.failed_index is not None:
        return PlanVerdict(valid=False, steps=len(actions), executed=len(rollout.steps),
                           failed_step=rollout.failed_index + 1, failed_action=rollout.failed_action,
                           reason=rollout.error)
    unmet = [] if rollout.reached_goal else world.unmet_goals(rollout.final_state)
    return PlanVerdict(valid=rollout.reached_goal, steps=len(actions), executed=len(rollout.steps),
                       unmet_goals=unmet)
