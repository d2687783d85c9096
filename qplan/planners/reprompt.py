"""Asking again when an answer cannot be used, in the two styles qplan offers.

``conversation`` (qplan's default) appends the unusable reply and a short format reminder to
the conversation. ``fresh`` (the paper's code) sends the decision's prompt again, built anew
with one error line at its top. With ``carry`` the error line of a decision that failed every
attempt is kept and opens the next prompt of the same module (proposals, ratings, actions),
whatever state that prompt is about, as the paper's code did.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

from qplan.planners.parsing import ParseError
from qplan.planners.prompts import render

T = TypeVar("T")
Messages = list[dict[str, str]]


def error_line(feedback: str) -> str:
    return f"Error in your previous answer: {feedback}\n" if feedback else ""


class Reasker:
    """Runs one decision: up to ``attempts`` calls until ``read`` accepts a reply."""

    def __init__(self, planner, attempts: int, style: str = "conversation", carry: bool = False):
        self.planner = planner
        self.attempts = max(1, attempts)
        self.style = style
        self.carry = carry
        self.leftover: dict[str, str] = {}

    def decide(self, purpose: str, build: Callable[[str], Messages], read: Callable[[str], T],
               answer_format: str, chat: bool = False) -> tuple[T | None, Messages]:
        """(the value read, or None when every attempt failed; the conversation so far).

        ``build(error)`` makes the decision's messages, ``error`` being the line to put at the
        top of its last user message ("" for none). With ``chat`` a fresh re-prompt is added to
        the conversation (the unusable reply stays in it); otherwise it replaces the prompt.
        """
        feedback = self.leftover.pop(purpose, "") if self.carry else ""
        messages = build(feedback)
        for attempt in range(self.attempts):
            if attempt:
                self.planner.progress.format_retries += 1
            reply = self.planner.complete(messages, purpose, attempt)
            answered = messages + [{"role": "assistant", "content": reply}]
            try:
                return read(reply), answered
            except ParseError as exc:
                feedback = str(exc)
            if self.style == "fresh":
                messages = answered + build(feedback)[-1:] if chat else build(feedback)
            else:
                messages = answered + [{"role": "user", "content": render(
                    "format_feedback", problem=feedback, format=answer_format)}]
        if self.carry:
            self.leftover[purpose] = feedback
        return None, messages

