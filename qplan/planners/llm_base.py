"""What every LLM planner shares: prompts' building blocks, the model call with
format-feedback re-prompts, and recording each call in the trace."""

from __future__ import annotations

from collections.abc import Callable, Hashable
from typing import Literal, TypeVar

from pydantic import Field, field_validator

from qplan.core.records import LLMCallEvent, StepEvent
from qplan.planners.base import Planner, PlannerOptions, PlanningTask
from qplan.planners.parsing import ParseError, parse_action_list
from qplan.planners.prompts import render

T = TypeVar("T")
FORMAT_RETRIES = 3


class Unparseable(Exception):
    """The model's answer still could not be read after the format re-prompts."""

    def __init__(self, problem: str, reply: str):
        super().__init__(problem)
        self.reply = reply


class LLMOptions(PlannerOptions):
    temperature: float = Field(0.7, ge=0, description="sampling temperature of every call")
    render: Literal["text", "llm"] = Field(
        "text", description="text: qplan's own state descriptions; llm: the model translates facts to prose")
    max_tokens: int | None = Field(None, ge=1, description="cap on each reply's length (the provider's default)")
    format_retries: int = Field(FORMAT_RETRIES, ge=0, description="re-prompts for an unreadable answer")

    @field_validator("max_tokens", mode="before")
    @classmethod
    def _empty_is_default(cls, value: object) -> object:
        return None if value == "" else value


class PaperReadingOptions(LLMOptions):
    """Options of the planners that have the paper's profile: how answers are read and re-asked."""

    profile: Literal["default", "paper"] = Field(
        "default", description="paper: every option below as the paper's published code behaved; "
        "options given explicitly still win")
    parse: Literal["tolerant", "paper"] = Field(
        "tolerant", description="tolerant: qplan's reader; paper: the first marked line only, actions compared "
        "verbatim with pddlgym's spelling (stack(a:default,b:default)), which the prompts then show")
    retry: Literal["conversation", "fresh"] = Field(
        "conversation", description="an unreadable answer is re-asked by a reminder appended to the "
        "conversation, or by the decision's prompt sent again with an error line at its top")
    carry_feedback: bool = Field(
        False, description="the error line of a decision that failed every attempt opens that module's next "
        "prompt, even about another state")


class LLMPlanner(Planner):
    """Base of the planners that ask a model."""

    Options = LLMOptions
    needs_model = True

    @property
    def paper_spelling(self) -> bool:
        return getattr(self.opts, "parse", "tolerant") == "paper"

    def kinds(self) -> frozenset[str]:
        # The paper's reading compares actions with pddlgym's spelling, which only PDDL has.
        return frozenset({"pddl"}) if self.paper_spelling else self.problem_kinds

    def kind_refusal(self, kind: str, where: str) -> str:
        if self.paper_spelling:
            return f"parse=paper compares actions with pddlgym's spelling; it needs a PDDL problem ({where} is {kind})"
        return super().kind_refusal(kind, where)

    def start(self, task: PlanningTask) -> None:
        self.task = task
        self.oracle = task.oracle
        self.view = task.view
        self._state_text: dict[Hashable, str] = {}
        self._goal_text: str | None = None

    @property
    def step_index(self) -> int:
        return self.progress.step

    @step_index.setter
    def step_index(self, value: int) -> None:
        self.progress.step = value

    # -- text of the problem ---------------------------------------------------
    def domain_text(self, variant: str = "") -> str:
        return "Description of the world:\n" + self.view.describe_domain(variant)

    def state_text(self, state: Hashable) -> str:
        if state not in self._state_text:
            if self.opts.render == "llm":
                self._state_text[state] = self._llm_render("render_state", self.view.state_facts(state))
            else:
                self._state_text[state] = self.view.describe_state(state)
        return self._state_text[state]

    def goal_text(self) -> str:
        if self._goal_text is None:
            if self.opts.render == "llm":
                self._goal_text = self._llm_render("render_goal", self.view.goal_facts())
            else:
                self._goal_text = self.view.describe_goal()
        return self._goal_text

    def _llm_render(self, template: str, facts: list[str]) -> str:
        objects = self.view.objects()
        messages = [
            {"role": "system", "content": render("render_system", domain=self.domain_text())},
            {"role": "user", "content": render(template, facts=", ".join(facts), objects=", ".join(objects))},
        ]
        # The paper's translation call; cached per state here and in the LLM cache.
        return self.complete(messages, purpose=template).strip()

    def read_actions(self, text: str, markers: tuple[str, ...]) -> list[str]:
        """The actions after a marker, read the way this world writes actions."""
        return parse_action_list(text, markers, finder=self.view.find_actions)

    def spelled(self, actions: list[str]) -> list[str]:
        """Actions as prompts show them: pddlgym's spelling when the paper's strict reading is on."""
        if self.paper_spelling:
            return [self.view.paper_action_form(a) for a in actions]
        return list(actions)

    @staticmethod
    def bullet(actions: list[str]) -> str:
        return "\n".join(f"- {a}" for a in actions) if actions else "(none)"

    # -- model calls -----------------------------------------------------------
    def complete(self, messages: list[dict[str, str]], purpose: str, attempt: int = 0) -> str:
        # The LLM layer leaves out old turns that would overflow the model's context window.
        messages = self.task.llm.fit(messages, self.task.model, self.opts.max_tokens)
        done = self.task.llm.complete(messages, self.task.model, temperature=self.opts.temperature,
                                      seed=self.task.seed, max_tokens=self.opts.max_tokens,
                                      metadata={"problem": self.task.problem.key, "render": self.opts.render})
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
        retries = self.opts.format_retries
        conversation = list(messages)
        for attempt in range(retries + 1):
            reply = self.complete(conversation, purpose, attempt)
            conversation = conversation + [{"role": "assistant", "content": reply}]
            try:
                return parse(reply), reply, conversation
            except ParseError as exc:
                if attempt == retries:
                    raise Unparseable(str(exc), reply) from None
                self.progress.format_retries += 1
                conversation = conversation + [{"role": "user", "content": render(
                    "format_feedback", problem=str(exc), format=answer_format)}]
        raise AssertionError("unreachable")

    def record_step(self, **fields) -> None:
        self.oracle.record(StepEvent(index=self.step_index, **fields))
