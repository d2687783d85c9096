"""Run one planner on one problem and turn what happened into a RunResult and a Trace."""

from __future__ import annotations

import time
import uuid
from collections.abc import Callable
from pathlib import Path
from typing import Any

from pydantic import ConfigDict

import qplan
from qplan.core.digest import problem_digest
from qplan.core.errors import (
    DeadlineExceeded,
    LLMAuthError,
    LLMError,
    QplanError,
    UsageError,
    WorldServiceError,
)
from qplan.core.oracle import BudgetedOracle
from qplan.core.order import ActionOrder
from qplan.core.plans import check_plan
from qplan.core.problem import LoadedProblem
from qplan.core.records import Event, LLMCallEvent, RunResult, Trace
from qplan.core.settings import RunConfig, RunSettings
from qplan.planners import registry
from qplan.planners.base import Outcome, PlanningTask


class RunOptions(RunSettings):
    """One run's options: the settings a bench's runs share, plus the run's own seed and model
    and what connects it to the outside (a shared LLM store, the API key)."""

    model_config = ConfigDict(extra="forbid", arbitrary_types_allowed=True)

    seed: int = 0
    model: str | None = None
    llm_store: Any = None  # a qplan.llm.store.Store to share between runs
    api_key: str | None = None  # never written to a trace or a result
    # "sorted", "recorded" (from the replay/ model's transcripts), "recorded:<transcripts.jsonl>",
    # or a qplan.core.order.ActionOrder.
    action_order: Any = "sorted"

    def settings(self) -> RunSettings:
        """The shared settings, as ``run.json`` and traces record them."""
        order = self.action_order
        name = order if isinstance(order, str) else getattr(order, "name", "custom")
        return RunSettings(**{**{k: getattr(self, k) for k in RunSettings.model_fields}, "action_order": name})


# failure_mode of runs that ended because something outside the planner failed (the model's
# server, the network, the clock); a resumed bench runs them again.
INFRASTRUCTURE = ("infrastructure", "auth", "deadline")


def run_config(problem: LoadedProblem, planner: str, options: RunOptions) -> RunConfig:
    """Everything ``qplan replay --rerun`` needs to execute this run again."""
    return RunConfig(
        **{**options.settings().model_dump(), "world": problem.backend},
        problem_path=str(problem.problem_path),
        domain_path=str(problem.domain_path) if problem.domain_path else None,
        planner=planner, seed=options.seed, model=options.model)


def options_from_config(config: RunConfig, cache: str = "only") -> RunOptions:
    return RunOptions(**{**config.shared().model_dump(), "cache": cache}, seed=config.seed, model=config.model)


def _digest_or_none(problem: LoadedProblem) -> str | None:
    try:
        return problem_digest(problem.problem_path, problem.domain_path)
    except (OSError, TypeError):  # a problem built in memory has no file to digest
        return None


def _check_deadline(deadline: float) -> None:
    if time.monotonic() > deadline:
        raise DeadlineExceeded("the run passed its --deadline")


def check_action_order(order: str, model: str | None) -> str:
    """The transcripts file a ``recorded`` order reads ("" for ``sorted``); usage errors otherwise."""
    if order == "sorted":
        return ""
    if order == "recorded":
        if not model or not model.startswith("replay/"):
            raise UsageError("action order 'recorded' reads the orders from the replay/ model's transcripts: "
                             "pass --model replay/<transcripts.jsonl> or use recorded:<transcripts.jsonl>")
        return model.removeprefix("replay/")
    if order.startswith("recorded:") and order.partition(":")[2]:
        return order.partition(":")[2]
    raise UsageError(f"unknown action order {order!r}; choose sorted, recorded or recorded:<transcripts.jsonl>")


def resolve_action_order(order: object, model: str | None, problem: LoadedProblem) -> ActionOrder:
    """The order source a run is given; recorded orders come from a transcripts file."""
    if isinstance(order, ActionOrder):
        return order
    path = check_action_order(str(order or "sorted"), model)
    if not path:
        return ActionOrder()
    from qplan.core.transcripts import recorded_order

    return recorded_order(path, problem.key)


def run_planner(problem: LoadedProblem, planner_name: str, options: RunOptions | None = None,
                listener: Callable[[Event], None] | None = None) -> tuple[RunResult, Trace]:
    """Solve ``problem`` with the named planner.

    Errors in the input (unknown planner, a planner that needs a model and got none) are
    raised; errors during the run end it with status ``error`` and are kept in the result.
    """
    options = options or RunOptions()
    spec = registry.spec(planner_name)
    planner_options = dict(options.planner_options)
    if spec.needs_model:
        from qplan.llm.context import planner_defaults

        # Model-specific defaults (short replies for local/ models); the user's options win.
        planner_options = {**planner_defaults(options.model), **planner_options}
    planner = spec.create(planner_options)
    reason = planner.cannot_run(problem.kind, options.model, problem.key)
    if reason:
        raise UsageError(reason)
    model = options.model if planner.needs_model else None
    action_order = resolve_action_order(options.action_order, options.model, problem)
    run_id = uuid.uuid4().hex[:12]
    trace = Trace(problem=problem.key, domain=problem.domain_name, planner=spec.name, model=model, run_id=run_id,
                  config=run_config(problem, spec.name, options))
    oracle = BudgetedOracle(problem.world, budget=options.budget, policy=options.accounting, trace=trace)
    if listener:
        oracle.subscribe(listener)
    deadline = None if options.deadline_s is None else time.monotonic() + options.deadline_s
    if deadline is not None:
        oracle.subscribe(lambda _event: _check_deadline(deadline))
    llm = None
    if planner.needs_model:
        from qplan.llm.client import LLMClient, LLMSettings

        settings = LLMSettings(cache=options.cache, api_base=options.api_base, api_key=options.api_key,
                               deadline=deadline)
        if options.timeout_s is not None:
            settings.timeout_s = options.timeout_s
        llm = LLMClient(settings, store=options.llm_store, run_id=run_id)
        trace.config.cache_path = str(Path(llm.store.path).resolve())
    task = PlanningTask(problem=problem.info(), oracle=oracle, seed=options.seed, max_steps=options.max_steps,
                        model=model, llm=llm, action_order=action_order, deadline=deadline)

    started = time.perf_counter()
    try:
        outcome = planner.solve(task)
    except UsageError:
        raise
    except DeadlineExceeded as exc:
        outcome = Outcome(status="error", error=str(exc), failure_mode="deadline")
    except LLMAuthError as exc:
        outcome = Outcome(status="error", error=str(exc), failure_mode="auth")
    except LLMError as exc:
        outcome = Outcome(status="error", error=str(exc), failure_mode="infrastructure")
    except WorldServiceError as exc:  # a served world that stopped answering: retried on resume
        outcome = Outcome(status="error", error=str(exc), failure_mode="infrastructure")
    except QplanError as exc:
        outcome = Outcome(status="error", error=str(exc), failure_mode="error")
    wall = time.perf_counter() - started

    wmq = oracle.wmq if outcome.external_wmq is None else outcome.external_wmq
    status = outcome.status
    # Every plan is judged by the world itself, whatever the planner says of it.
    try:
        verdict = check_plan(problem.world, outcome.plan)
        reached = verdict.valid
    except WorldServiceError as exc:  # the served world went away: the plan cannot be judged
        reached, status = False, "error"
        outcome = Outcome(status="error", plan=outcome.plan, error=outcome.error or str(exc),
                          failure_mode="infrastructure", steps=outcome.steps,
                          format_retries=outcome.format_retries)
    if status == "solved" and not reached:
        status = "error"
        outcome.error = outcome.error or f"the returned plan does not reach the goal ({verdict.summary()})"
    within = options.budget is None or wmq <= options.budget
    if status == "solved" and not within:
        status = "budget_exhausted"
    success = reached and within and status == "solved"

    calls = [e for e in trace.events if isinstance(e, LLMCallEvent)]
    costs = [e.cost_usd for e in calls]
    result = RunResult(
        problem=problem.key,
        problem_path=str(problem.problem_path),
        domain=problem.domain_name,
        planner=spec.name,
        model=model,
        success=success,
        status=status,
        plan=outcome.plan,
        wmq=wmq,
        budget=options.budget,
        plan_length=len(outcome.plan),
        plan_cost=_plan_cost(problem.world, outcome.plan),
        optimal_length=problem.optimal_length,
        llm_calls=len(calls),
        prompt_tokens=sum(e.prompt_tokens for e in calls),
        completion_tokens=sum(e.completion_tokens for e in calls),
        cost_usd=None if (not calls or any(c is None for c in costs)) else sum(costs),
        wall_s=round(wall, 6),
        seed=options.seed,
        accounting=options.accounting,
        error=outcome.error,
        failure_mode=outcome.failure_mode if not success else None,
        steps=outcome.steps,
        format_retries=outcome.format_retries,
        search_stats=outcome.search_stats,
        invalid_queries=oracle.invalid_queries,
        repeated_queries=oracle.repeated_queries,
        qplan_version=qplan.__version__,
        world_model=problem.backend,
        run_id=run_id,
        problem_sha256=_digest_or_none(problem),
        max_steps=options.max_steps,
        planner_options=dict(options.planner_options),
        world_s=round(oracle.world_s, 6),
        llm_s=round(sum(e.latency_s for e in calls), 6),
    )
    # The trace keeps the outcome too, so a replay can compare against it.
    trace.config.plan = list(result.plan)
    trace.config.status = result.status
    return result, trace


def _plan_cost(world, plan: list[str]) -> int:
    """Total action cost where the world knows costs (the SAS+ world), else the length."""
    cost = getattr(world, "plan_cost", None)
    if cost is None:
        return len(plan)
    try:
        return int(cost(plan))
    except QplanError:
        return len(plan)
