"""Boomerang: the model proposes a whole plan from the start; the world checks it.

Each decision the model writes a complete action sequence from the starting state. The
oracle plays it from the start (transitions it already knows cost nothing). A refused action
is reported with its index and the actions that were valid there; a sequence that ends short
of the goal is reported with the goal facts still unmet. The next prompt shows the states the
sequence passed through and that feedback; the conversation keeps every earlier attempt.

Option ``parse``: ``tolerant`` (default) or ``paper``. ``paper`` reads answers exactly as
the paper's code did (first "Action Sequence:" line split on ", ", each action compared
verbatim with pddlgym's spelling such as ``stack(a:default,b:default)``, goal checked only
after the whole sequence, no format re-prompts), which reproduces its recorded runs; prompts
then spell actions the same way. ``stop_at_goal`` (default: true, false with ``parse=paper``)
says whether a rollout stops as soon as it reaches the goal. ``profile=paper`` sets both.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from qplan.core.words import count_of
from qplan.planners.base import Outcome, PlanningTask
from qplan.planners.llm_base import LLMOptions, LLMPlanner, Unparseable
from qplan.planners.parsing import paper_sequence
from qplan.planners.prompts import render

MARKERS = ("Action Sequence", "Actions", "Action Plan", "Plan")
FORMAT = "end with a line 'Action Sequence: <action 1>, <action 2>, ...'"


class BoomerangOptions(LLMOptions):
    profile: Literal["default", "paper"] = Field(
        "default", description="paper: parse=paper and stop_at_goal=false, as the paper's published code ran")
    parse: Literal["tolerant", "paper"] = Field(
        "tolerant", description="tolerant: qplan's reader; paper: the first 'Action Sequence:' line split on ', ', "
        "each piece compared verbatim with pddlgym's spelling, no format re-prompts")
    stop_at_goal: bool | None = Field(
        None, description="stop a rollout as soon as it reaches the goal, or play the whole sequence and test "
        "the goal at its end (unset: false with parse=paper, true otherwise)")


class Boomerang(LLMPlanner):
    Options = BoomerangOptions
    paper_profile = {"parse": "paper", "stop_at_goal": False}

    def search(self, task: PlanningTask) -> Outcome:
        self.start(task)
        self.parse_mode = self.opts.parse
        # The paper's code tested the goal only after the whole sequence; unset, parse=paper implies it.
        self.stop_at_goal = self.opts.stop_at_goal if self.opts.stop_at_goal is not None else self.parse_mode != "paper"
        start = self.oracle.initial_state
        messages = [{"role": "system", "content": render("boomerang_system", domain=self.domain_text())},
                    {"role": "user", "content": self.first_prompt()}]
        for step in range(task.max_steps):
            self.step_index = step
            try:
                actions, reply, messages = self.propose(messages)
            except Unparseable as exc:
                messages = messages + [{"role": "assistant", "content": exc.reply}]
                feedback = f"No action sequence could be read from your answer ({exc})."
                self.record_step(feedback=feedback, data={"unparseable": True})
                messages.append({"role": "user", "content": self.retry_prompt(feedback, [])})
                continue
            steps, failed, feedback, reached = self.play(start, actions)
            self.record_step(proposal=actions, executed=[a for a, _ in steps], failed_index=failed,
                             feedback=feedback, reached_goal=reached)
            if reached:
                return Outcome(status="solved", plan=[a for a, _ in steps], steps=step + 1)
            messages = messages + [{"role": "user", "content": self.retry_prompt(feedback, steps)}]
        return Outcome(status="step_limit", steps=task.max_steps, failure_mode="step_limit",
                       error=f"no plan reached the goal within {count_of(task.max_steps, 'decision')}")

    def propose(self, messages):
        if self.parse_mode == "paper":
            reply = self.complete(messages, "propose")
            return paper_sequence(reply), reply, messages + [{"role": "assistant", "content": reply}]
        return self.ask(messages, lambda text: self.read_actions(text, MARKERS),
                        "propose", FORMAT)

    def play(self, start, actions: list[str]):
        """Roll ``actions`` out from the start: (steps, failed index, feedback, reached goal)."""
        state, steps = start, []
        for index, action in enumerate(actions):
            valid = self.oracle.valid_actions(state)
            if self.parse_mode == "paper":
                spelled = {self.view.paper_action_form(a): a for a in valid}
                if action not in spelled:
                    return steps, index, self.refusal(action, index, valid, "it is not one of the valid actions"), False
                action = spelled[action]
            answer = self.oracle.query(state, action)
            if not answer.ok:
                return steps, index, self.refusal(action, index, valid, answer.error), False
            state = answer.next_state
            steps.append((answer.action, state))
            if self.stop_at_goal and self.oracle.is_goal(state):
                return steps, None, None, True
        if self.oracle.is_goal(state):
            return steps, None, None, True
        unmet = self.oracle.unmet_goals(state)
        feedback = (f"Every action of the sequence could be carried out, but it ended in a state where the "
                    f"goal does not hold. Goal facts still unmet: {', '.join(unmet)}.")
        return steps, None, feedback, False

    def refusal(self, action: str, index: int, valid: list[str], reason: str) -> str:
        return (f"The action {action} at index {index} (step {index + 1}) could not be carried out: {reason}. "
                f"The actions that were valid at that point: {', '.join(self.spelled(valid)) or 'none'}.")

    def first_prompt(self) -> str:
        start = self.oracle.initial_state
        return render("boomerang_first", start=self.state_text(start),
                      valid=self.bullet(self.spelled(self.oracle.valid_actions(start))), goal=self.goal_text())

    def retry_prompt(self, feedback: str, steps) -> str:
        start = self.oracle.initial_state
        visited = "\n".join(f"{action}:\n{self.state_text(state)}" for action, state in steps) or "(none)"
        return render("boomerang_retry", feedback=feedback, visited=visited, start=self.state_text(start),
                      valid=self.bullet(self.spelled(self.oracle.valid_actions(start))), goal=self.goal_text())
