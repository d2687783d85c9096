"""What every LLM planner shares: prompts' building blocks, the model call with
format-feedback re-prompts, and recording each call in the trace."""

from __future__ import annotations

from collections.abc import Callable, Hashable
from typing import TypeVar

from qplan.core.errors import UsageError
from qplan.core.records import LLMCallEvent, StepEvent
from qplan.planners.base import Planner, PlanningTask
from qplan.planners.parsing import ParseError, parse_action_list
from qplan.planners.prompts import render

T = TypeVar("T")
FORMAT_RETRIES = 3
RENDER_MODES = ("text", "llm")


class Unparseable(Exception):
    """The model's answer still could not be read after the format re-prompts."""

    def __init__(self, problem: str, reply: str):
        super().__init__(problem)
        self.reply = reply


def option(options: dict, name: str, default, cast: Callable = str):
    value = options.get(name, default)
    try:
        return cast(value)
    except (TypeError, ValueError):
        raise UsageError(f"planner option {name}={value!r} is not a valid {cast.__name__}") from None


class LLMPlanner(Planner):
    """Base of the planners that ask a model.

    Options: temperature (0.7), render (text | llm), max_tokens, format_retries (3).
    """

    needs_model = True

    def start(self, task: PlanningTask) -> None:
        if task.llm is None or task.model is None:
            raise UsageError(f"planner {self.name} needs a model: pass --model")
        self.task = task
        self.oracle = task.oracle
        self.world = task.oracle.world
        self.temperature = option(self.options, "temperature", 0.7, float)
        max_tokens = self.options.get("max_tokens")
        self.max_tokens = None if max_tokens in (None, "") else option(self.options, "max_tokens", 0, int)
        self.render_mode = option(self.options, "render", "text")
        if self.render_mode not in RENDER_MODES:
            raise UsageError(f"render must be one of {', '.join(RENDER_MODES)}, not {self.render_mode!r}")
        self.max_format_retries = option(self.options, "format_retries", FORMAT_RETRIES, int)
        self.format_retries = 0
        self.step_index = 0
        self._state_text: dict[Hashable, str] = {}
        self._goal_text: str | None = None

    # -- text of the problem ---------------------------------------------------
    def domain_text(self, variant: str = "") -> str:
        return "Description of the world:\n" + self.world.describe_domain(variant)

    def state_text(self, state: Hashable) -> str:
        if state not in self._state_text:
            if self.render_mode == "llm":
                self._state_text[state] = self._llm_render("render_state", self.world.state_facts(state))
            else:
                self._state_text[state] = self.world.describe_state(state)
        return self._state_text[state]

    def goal_text(self) -> str:
        if self._goal_text is None:
            if self.render_mode == "llm":
                self._goal_text = self._llm_render("render_goal", self.world.goal_facts())
            else:
                self._goal_text = self.world.describe_goal()
        return self._goal_text

    def _llm_render(self, template: str, facts: list[str]) -> str:
        objects = sorted(getattr(getattr(self.world, "problem", None), "objects", {}))
        messages = [
            {"role": "system", "content": render("render_system", domain=self.domain_text())},
            {"role": "user", "content": render(template, facts=", ".join(facts), objects=", ".join(objects))},
        ]
        # The paper's translation call; cached per state here and in the LLM cache.
        return self.complete(messages, purpose=template).strip()

    def read_actions(self, text: str, markers: tuple[str, ...]) -> list[str]:
        """The actions after a marker, read the way this world writes actions."""
        return parse_action_list(text, markers, finder=self.world.find_actions)

    @staticmethod
    def bullet(actions: list[str]) -> str:
        return "\n".join(f"- {a}" for a in actions) if actions else "(none)"

    # -- model calls -----------------------------------------------------------
    def complete(self, messages: list[dict[str, str]], purpose: str, attempt: int = 0) -> str:
        # The LLM layer leaves out old turns that would overflow the model's context window.
        messages = self.task.llm.fit(messages, self.task.model, self.max_tokens)
        done = self.task.llm.complete(messages, self.task.model, temperature=self.temperature, seed=self.task.seed,
                                      max_tokens=self.max_tokens, metadata={"problem": self.task.problem.key})
        self.oracle.record(LLMCallEvent(
            model=done.model, purpose=purpose, step=self.step_index, attempt=attempt, messages=messages,
            text=done.text, prompt_tokens=done.prompt_tokens, completion_tokens=done.completion_tokens,
            cost_usd=done.cost_usd, latency_s=done.latency_s, cached=done.cached))
        return done.text

    def ask(self, messages: list[dict[str, str]], parse: Callable[[str], T], purpose: str,
            answer_format: str) -> tuple[T, str, list[dict[str, str]]]:
        """Call the model and parse its answer; an unreadable answer gets up to
        ``format_retries`` (3) short format reminders. Returns (parsed value, reply, the
        conversation including the reply)."""
        retries = self.max_format_retries
        conversation = list(messages)
        for attempt in range(retries + 1):
            reply = self.complete(conversation, purpose, attempt)
            conversation = conversation + [{"role": "assistant", "content": reply}]
            try:
                return parse(reply), reply, conversation
            except ParseError as exc:
                if attempt == retries:
                    raise Unparseable(str(exc), reply) from None
                self.format_retries += 1
                conversation = conversation + [{"role": "user", "content": render(
                    "format_feedback", problem=str(exc), format=answer_format)}]
        raise AssertionError("unreachable")

    def record_step(self, **fields) -> None:
        self.oracle.record(StepEvent(index=self.step_index, **fields))
