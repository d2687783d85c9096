"""Run one planner on one problem and turn what happened into a RunResult and a Trace."""

from __future__ import annotations

import random
import time
import uuid
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import qplan
from qplan.core.errors import (
    BudgetExhausted,
    ContextExhaustedError,
    LLMAuthError,
    QplanError,
    UsageError,
)
from qplan.core.oracle import BudgetedOracle, plan_reaches_goal
from qplan.core.records import Event, LLMCallEvent, RunResult, Trace
from qplan.domains.load import LoadedProblem
from qplan.planners import registry
from qplan.planners.base import Outcome, PlanningTask


@dataclass
class RunOptions:
    budget: int | None = 20
    seed: int = 0
    accounting: str = "unique"
    max_steps: int = 20
    model: str | None = None
    cache: str = "on"
    api_base: str | None = None
    planner_options: dict[str, object] = field(default_factory=dict)
    llm_store: object | None = None  # a qplan.llm.store.Store to share between runs
    api_key: str | None = None  # never written to a trace or a result


def run_config(problem: LoadedProblem, planner: str, options: RunOptions) -> dict[str, object]:
    """Everything ``qplan replay --rerun`` needs to execute this run again."""
    return {
        "problem_path": str(problem.problem_path),
        "domain_path": str(problem.domain_path) if problem.domain_path else None,
        "planner": planner,
        "budget": options.budget,
        "seed": options.seed,
        "accounting": options.accounting,
        "max_steps": options.max_steps,
        "model": options.model,
        "api_base": options.api_base,
        "planner_options": dict(options.planner_options),
    }


def options_from_config(config: dict[str, object], cache: str = "only") -> RunOptions:
    return RunOptions(budget=config.get("budget"), seed=int(config.get("seed", 0)),
                      accounting=str(config.get("accounting", "unique")), max_steps=int(config.get("max_steps", 20)),
                      model=config.get("model"), cache=cache, api_base=config.get("api_base"),
                      planner_options=dict(config.get("planner_options") or {}))


def run_planner(problem: LoadedProblem, planner_name: str, options: RunOptions | None = None,
                listener: Callable[[Event], None] | None = None) -> tuple[RunResult, Trace]:
    """Solve ``problem`` with the named planner.

    Errors in the input (unknown planner, a planner that needs a model and got none) are
    raised; errors during the run end it with status ``error`` and are kept in the result.
    """
    options = options or RunOptions()
    spec = registry.spec(planner_name)
    if spec.needs_model and not options.model:
        raise UsageError(f"planner {spec.name} needs a model: pass --model")
    if spec.pddl_only and problem.kind != "pddl":
        raise UsageError(f"{spec.name} runs Fast Downward, which reads only PDDL; {problem.key} is a "
                         f"{problem.kind} task: use bfs or an LLM planner")
    if spec.needs_model:
        from qplan.llm.context import planner_defaults

        # Model-specific defaults (short replies for local/ models); the user's options win.
        options.planner_options = {**planner_defaults(options.model), **options.planner_options}
    planner = registry.create(spec.name, options.planner_options)
    run_id = uuid.uuid4().hex[:12]
    trace = Trace(problem=problem.key, domain=problem.domain_name, planner=spec.name,
                  model=options.model if spec.needs_model else None, run_id=run_id,
                  config=run_config(problem, spec.name, options))
    oracle = BudgetedOracle(problem.world, budget=options.budget, policy=options.accounting, trace=trace)
    if listener:
        oracle.subscribe(listener)
    llm = None
    if spec.needs_model:
        from qplan.llm.client import LLMClient, LLMSettings

        llm = LLMClient(LLMSettings(cache=options.cache, api_base=options.api_base, api_key=options.api_key),
                        store=options.llm_store, run_id=run_id)
        trace.config["cache_path"] = str(Path(llm.store.path).resolve())
    task = PlanningTask(problem=problem, oracle=oracle, seed=options.seed, max_steps=options.max_steps,
                        model=options.model if spec.needs_model else None, llm=llm,
                        rng=random.Random(options.seed))

    started = time.perf_counter()
    try:
        outcome = planner.solve(task)
    except BudgetExhausted as exc:
        outcome = Outcome(status="budget_exhausted", error=str(exc), failure_mode="budget_exhausted",
                          steps=getattr(planner, "step_index", 0) + 1)
    except (UsageError, LLMAuthError):
        raise  # fixed by changing the command (a key, a model name), not by running again
    except ContextExhaustedError as exc:
        outcome = Outcome(status="context_exhausted", error=str(exc), failure_mode="context_exhausted",
                          steps=getattr(planner, "step_index", 0))
    except QplanError as exc:
        outcome = Outcome(status="error", error=str(exc), failure_mode="error")
    wall = time.perf_counter() - started

    wmq = oracle.wmq if outcome.external_wmq is None else outcome.external_wmq
    status = outcome.status
    reached = False
    if outcome.plan:
        reached, rollout = plan_reaches_goal(problem.world, outcome.plan)
        if status == "solved" and not reached:
            status = "error"
            outcome.error = outcome.error or f"the returned plan does not reach the goal (step {rollout.failed_index})"
    elif problem.world.is_goal(oracle.initial_state) and status == "solved":
        reached = True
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
        model=options.model if spec.needs_model else None,
        success=success,
        status=status,
        plan=outcome.plan,
        wmq=wmq,
        budget=options.budget,
        plan_length=len(outcome.plan),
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
        format_retries=int(getattr(planner, "format_retries", 0)),
        search_stats=outcome.search_stats,
        invalid_queries=oracle.invalid_queries,
        repeated_queries=oracle.repeated_queries,
        qplan_version=qplan.__version__,
        run_id=run_id,
    )
    # The trace keeps the outcome too, so a replay can compare against it.
    trace.config["plan"] = list(result.plan)
    trace.config["status"] = result.status
    return result, trace
