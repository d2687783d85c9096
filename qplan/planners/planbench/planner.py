"""PlanBench's plan-generation baselines and its LLM-Modulo back-prompting, as qplan planners.

``planbench`` sends PlanBench's prompt once (one-shot or zero-shot, natural language or PDDL),
reads the plan with PlanBench's rules and plays it through the oracle: every step executed
before the first refused one is a WMQ, as VAL checks a plan step by step.

``backprompt`` is PlanBench's back-prompting loop: the plan is played through the oracle, and
the first refused step's unmet preconditions (or the unmet goals) come back in PlanBench's
words, in the same conversation, until the plan works or ``rounds`` (15) replies have been
checked. Like PlanBench it stops early when a reply cannot be read (``could_not_extract``) or
the conversation no longer fits the model's context window (``context_window_hit``). Each
round's check is a rollout from the start; under the oracle's ``unique`` accounting only
transitions not executed in an earlier round are charged (docs/accounting.md).
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import Field

from qplan.core.actions import format_action, split_action
from qplan.core.errors import ActionSyntaxError, ContextExhaustedError, UsageError
from qplan.core.records import LLMCallEvent, StepEvent
from qplan.planners.base import Outcome, Planner, PlannerOptions, PlanningTask
from qplan.planners.planbench import prompts
from qplan.planners.planbench.examples import example_plan, previous_instance
from qplan.planners.planbench.extract import (
    ExtractionError,
    blocksworld_plan,
    extract,
    tracked_actions,
)
from qplan.planners.planbench.feedback import (
    goal_message,
    precondition_message,
    read_atoms,
    unmet_preconditions,
)
from qplan.planners.planbench.pddl_text import domain_actions, domain_schemas, read_problem
from qplan.planners.planbench.vocab import Vocabulary, vocabulary

ROUNDS = 15  # PlanBench's threshold_feedback_amount
SYSTEM = (prompts.TEXTS / "system.txt").read_text(encoding="utf-8")


class PlanBenchOptions(PlannerOptions):
    prompt: Literal["one_shot", "zero_shot", "state_tracking"] = Field(
        "one_shot", description="one_shot: a solved example problem first (PlanBench's instance N-1); zero_shot: "
        "none; state_tracking: the example's plan with the state after every step (nl)")
    form: Literal["nl", "pddl"] = Field(
        "nl", description="nl: PlanBench's English wording (Blocksworld, Logistics); pddl: the domain and problem files")
    intro: Literal[prompts.INTRO_NAMES] = Field(
        "auto", description="which of PlanBench's domain introductions (nl): auto picks the one its recorded "
        "runs of this prompt used; base, clear_rule, clear_rule_space (Blocksworld), base, examples (Logistics)")
    final_newline: Literal["auto", "yes", "no"] = Field(
        "auto", description="end the prompt with a newline, as PlanBench's recorded I/O runs do (auto: yes for "
        "planbench, no for backprompt)")
    example: str = Field(
        "previous", description="one-shot example problem: previous (instance-(N-1).pddl beside the problem, "
        "PlanBench's choice; zero-shot when there is none) or a problem file")
    example_plans: str = Field(
        "", description="file with PlanBench's plan of the example (its optimal_plans JSON or a results file); "
        "empty: optimal_plans_<folder>.json beside the problems' folder, else Fast Downward A* with LM-cut")
    layout: Literal[prompts.LAYOUTS] = Field(
        "runs", description="pddl: runs (the layout of PlanBench's recorded runs) or code (what its current code "
        "sends: a longer zero-shot instruction ending in [PLAN], the example plan's cost line)")
    temperature: float = Field(0.0, ge=0, description="sampling temperature (PlanBench used 0)")
    max_tokens: int | None = Field(None, ge=1, description="cap on each reply's length (the provider's default)")


class BackPromptOptions(PlanBenchOptions):
    form: Literal["nl"] = Field("nl", description="back-prompting speaks English: nl only")
    rounds: int = Field(ROUNDS, ge=1, description="most replies checked (PlanBench: 15)")
    context: Literal["stop", "trim"] = Field(
        "stop", description="when the conversation outgrows the context window: stop (PlanBench) or leave out "
        "the oldest turns (qplan's default for other planners)")


def canonical(line: str) -> str:
    """``(unstack d c)`` -> ``unstack(d,c)``; a line qplan cannot read as an action stays as it is,
    and the oracle refuses it."""
    try:
        name, args = split_action(line)
    except ActionSyntaxError:
        return line
    return format_action(name, args)


class PlanBenchIO(Planner):
    """One call: PlanBench's prompt, its extraction, the plan played through the oracle."""

    Options = PlanBenchOptions
    needs_model = True
    problem_kinds = frozenset({"pddl"})
    loop = False

    # -- the prompt ------------------------------------------------------------
    def prepare(self, task: PlanningTask) -> None:
        self.task = task
        self.oracle = task.oracle
        info = task.problem
        if info.domain_path is None:
            raise UsageError(f"planner {self.name} needs the problem's PDDL domain file")
        self.actions = domain_actions(info.domain_path)
        self.vocab: Vocabulary | None = vocabulary(task.view.style) or vocabulary(task.view.name)
        if self.opts.prompt == "state_tracking" and self.opts.form != "nl":
            raise UsageError("PlanBench's state-tracking prompt is in English: use -o form=nl")
        if self.opts.form == "nl" and self.vocab is None:
            raise UsageError(f"PlanBench words plans in English only for Blocksworld and Logistics; "
                             f"{info.key} is {task.view.name}: use -o form=pddl")

    def example_problem(self):
        if self.opts.prompt == "zero_shot":
            return None
        if self.opts.example != "previous":
            path = Path(self.opts.example)
            if not path.is_file():
                raise UsageError(f"example problem not found: {path}")
            return path
        return previous_instance(self.task.problem.problem_path)

    def build_prompt(self) -> str:
        info = self.task.problem
        example = self.example_problem()
        # without an example the prompt is zero-shot, and so is the reading of the reply
        self.tracked = self.opts.prompt == "state_tracking" and example is not None
        if example is None and self.opts.prompt != "zero_shot":
            self.oracle.note(f"no example problem beside {info.problem_path.name}: zero-shot prompt")
        final_newline = {"yes": True, "no": False}.get(self.opts.final_newline, not self.loop)
        plans_file = Path(self.opts.example_plans) if self.opts.example_plans else None
        plan = None
        if example is not None:
            plan, source = example_plan(example, info.domain_path, plans_file)
            self.oracle.note(f"one-shot example {example.name}, its plan from {source}", example=str(example))
        if self.opts.form == "pddl":
            domain_text = info.domain_path.read_text(encoding="utf-8")
            shown = None if example is None else (example.read_text(encoding="utf-8"), plan)
            return prompts.pddl_prompt(domain_text, info.problem_path.read_text(encoding="utf-8"), shown,
                                       final_newline, self.opts.layout)
        domain = self.vocab.domain
        prompt_type = self.opts.prompt if example is not None else "zero_shot"
        variant = self.opts.intro if self.opts.intro != "auto" else prompts.default_intro(domain, prompt_type, self.loop)
        shown_nl = None
        if example is not None:
            steps = [split_action(line) for line in plan]
            shown_nl = (read_problem(example), steps)
            if self.tracked:
                return prompts.tracked_prompt(prompts.intro(domain, variant), read_problem(info.problem_path),
                                              self.vocab, shown_nl[0], steps, domain_schemas(info.domain_path),
                                              final_newline)
        return prompts.nl_prompt(prompts.intro(domain, variant), read_problem(info.problem_path), self.vocab,
                                 shown_nl, final_newline)

    # -- the model -------------------------------------------------------------
    def call(self, messages: list[dict[str, str]], purpose: str) -> str:
        done = self.task.llm.complete(messages, self.task.model, temperature=self.opts.temperature,
                                      seed=self.task.seed, max_tokens=self.opts.max_tokens,
                                      metadata={"problem": self.task.problem.key})
        self.oracle.record(LLMCallEvent(
            model=done.model, purpose=purpose, step=self.progress.step, messages=messages, text=done.text,
            prompt_tokens=done.prompt_tokens, completion_tokens=done.completion_tokens, cost_usd=done.cost_usd,
            latency_s=done.latency_s, cached=done.cached))
        return done.text

    def read_plan(self, reply: str) -> tuple[list[str], list[str]]:
        """(PDDL lines PlanBench extracts, the same in PlanBench's readable form)."""
        if self.tracked:
            reply = tracked_actions(reply)
        if self.opts.form == "nl" and self.vocab.domain == "blocksworld":
            return blocksworld_plan(reply, self.actions, self.vocab)
        plan = extract(reply, self.opts.form, self.actions, self.vocab)
        return plan, plan

    def check(self, plan: list[str]):
        return self.oracle.rollout([canonical(line) for line in plan])

    def search(self, task: PlanningTask) -> Outcome:
        self.prepare(task)
        messages = [{"role": "system", "content": SYSTEM}, {"role": "user", "content": self.build_prompt()}]
        reply = self.call(messages, "plan")
        try:
            plan, readable = self.read_plan(reply)
        except ExtractionError as exc:
            self._step(data={"could_not_extract": True, "extracted": None}, feedback=str(exc))
            return Outcome(status="no_plan", steps=1, failure_mode="unparseable", error=f"could not extract: {exc}")
        rollout = self.check(plan)
        self._step(proposal=[canonical(a) for a in plan], executed=rollout.actions,
                   failed_index=rollout.failed_index, feedback=rollout.error, reached_goal=rollout.reached_goal,
                   data={"extracted": plan, "readable": readable})
        return self.outcome(rollout, 1)

    def _step(self, **fields) -> None:
        self.oracle.record(StepEvent(index=self.progress.step, **fields))

    @staticmethod
    def outcome(rollout, steps: int) -> Outcome:
        if rollout.reached_goal:
            return Outcome(status="solved", plan=rollout.actions, steps=steps)
        if rollout.failed_index is not None:
            return Outcome(status="no_plan", steps=steps, failure_mode="invalid_action",
                           error=f"step {rollout.failed_index + 1} {rollout.failed_action}: {rollout.error}")
        return Outcome(status="no_plan", steps=steps, failure_mode="goal_not_reached",
                       error="the plan runs but does not reach the goal")


class BackPrompt(PlanBenchIO):
    """PlanBench's LLM-Modulo loop: plan, check, feed back the first failure, again."""

    Options = BackPromptOptions
    loop = True

    def feedback(self, plan: list[str], rollout) -> str | None:
        """PlanBench's message for a failed plan; None when VAL would give no repair advice
        (an action naming an object the problem lacks, a wrong number of arguments)."""
        if rollout.failed_index is None:
            unmet = read_atoms(", ".join(self.oracle.unmet_goals(rollout.final_state)))
            return goal_message(unmet, self.vocab)
        unmet = unmet_preconditions(rollout.error)
        if not unmet:
            return None
        name, args = split_action(plan[rollout.failed_index])
        if name not in self.vocab.actions:
            return None
        return precondition_message(rollout.failed_index + 1, (name, args), unmet, self.vocab)

    def fits(self, messages: list[dict[str, str]]) -> bool:
        if self.opts.context == "trim":
            return True
        try:
            return self.task.llm.fit(messages, self.task.model, self.opts.max_tokens) == messages
        except ContextExhaustedError:
            return False

    def search(self, task: PlanningTask) -> Outcome:
        self.prepare(task)
        messages = [{"role": "system", "content": SYSTEM}, {"role": "user", "content": self.build_prompt()}]
        limit = min(self.opts.rounds, task.max_steps)
        rounds, rollout = 0, None
        while rounds < limit:
            self.progress.step = rounds
            if not self.fits(messages):
                self.oracle.note("the conversation no longer fits the context window", context_window_hit=True)
                return Outcome(status="context_exhausted", steps=rounds, failure_mode="context_exhausted",
                               error=f"context window hit after {rounds} rounds")
            if self.opts.context == "trim":
                messages = self.task.llm.fit(messages, self.task.model, self.opts.max_tokens)
            try:
                reply = self.call(messages, "plan" if rounds == 0 else "replan")
            except ContextExhaustedError as exc:
                self.oracle.note(f"the model refused the conversation: {exc}", context_window_hit=True)
                return Outcome(status="context_exhausted", steps=rounds, failure_mode="context_exhausted",
                               error=f"context window hit after {rounds} rounds")
            messages = [*messages, {"role": "assistant", "content": reply}]
            try:
                plan, readable = self.read_plan(reply)
            except ExtractionError as exc:
                self._step(feedback=str(exc), data={"could_not_extract": True, "extracted": None})
                return Outcome(status="no_plan", steps=rounds, failure_mode="unparseable",
                               error=f"could not extract: {exc}")
            rounds += 1
            rollout = self.check(plan)
            message = None if rollout.reached_goal else self.feedback(plan, rollout)
            self._step(proposal=[canonical(a) for a in plan], executed=rollout.actions,
                       failed_index=rollout.failed_index, feedback=message or rollout.error,
                       reached_goal=rollout.reached_goal,
                       data={"extracted": plan, "readable": readable, "message": message, "round": rounds})
            if rollout.reached_goal:
                break
            if message is None:
                self.oracle.note("VAL gives no repair advice for this plan: the loop stops")
                break
            if rounds < limit:
                messages = [*messages, {"role": "user", "content": message}]
        return self.outcome(rollout, rounds)
