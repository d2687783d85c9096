"""No interaction: one model call writes the whole plan, which is then checked.

``io`` asks for the plan directly with one worked example; ``io-cot`` asks the model to track
the state after every action; ``io-p`` rewords pick-up/put-down so that block-on-block moves
are spelled unstack/stack; ``io-cot-p`` adds to ``io-cot`` the goal repeated after every
action-state pair. Only format re-prompts add calls; the plan is played once through the
oracle, stopping at the first refused action.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from qplan.planners.base import Outcome, PlanningTask
from qplan.planners.llm_base import LLMOptions, LLMPlanner, Unparseable
from qplan.planners.prompts import example, render

VARIANTS = {  # name -> (system template, example kind, description variant)
    "io": ("io_system", "io", ""),
    "io-p": ("io_system", "io", "p"),
    "io-cot": ("io_cot_system", "cot", ""),
    "io-cot-p": ("io_cot_p_system", "cotp", "p"),
}


class IOOptions(LLMOptions):
    variant: Literal["io", "io-p", "io-cot", "io-cot-p"] = Field("io", description="which I/O prompt (set by the name)")


class InputOutput(LLMPlanner):
    Options = IOOptions

    def search(self, task: PlanningTask) -> Outcome:
        self.start(task)
        template, kind, variant = VARIANTS[self.opts.variant]
        system = render(template, domain=self.domain_text(variant), example=example(self.view.style, kind))
        start = self.oracle.initial_state
        user = render("io_user", start=self.state_text(start), goal=self.goal_text())
        messages = [{"role": "system", "content": system}, {"role": "user", "content": user}]
        try:
            plan, _, _ = self.ask(messages, lambda t: self.read_actions(t, ("Action Sequence", "Actions", "Plan")),
                "plan", "end with a line 'Action Sequence: <action 1>, <action 2>, ...'")
        except Unparseable as exc:
            self.record_step(feedback=str(exc), data={"unparseable": True})
            return Outcome(status="no_plan", steps=1, failure_mode="unparseable", error=f"unreadable plan: {exc}")
        rollout = self.oracle.rollout(plan)
        reached = rollout.reached_goal
        self.record_step(proposal=plan, executed=rollout.actions, failed_index=rollout.failed_index,
                         feedback=rollout.error, reached_goal=reached)
        if reached:
            return Outcome(status="solved", plan=rollout.actions, steps=1)
        if rollout.failed_index is not None:
            return Outcome(status="no_plan", steps=1, failure_mode="invalid_action",
                           error=f"step {rollout.failed_index + 1} {rollout.failed_action}: {rollout.error}")
        return Outcome(status="no_plan", steps=1, failure_mode="goal_not_reached",
                       error="the plan runs but does not reach the goal")
