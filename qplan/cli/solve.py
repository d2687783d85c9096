"""qplan solve: one planner on one problem."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer

from qplan.cli import options as opt
from qplan.cli.errors import clean_exit, fail
from qplan.core.defaults import DEFAULT_BUDGET
from qplan.core.errors import UsageError


@clean_exit
def solve(
    problem: Annotated[Path, typer.Argument(help="Problem file, a world plugin's problem, or a served world's "
                                            "URL (http://HOST:PORT, see 'qplan serve-world').")],
    planner: opt.Planner = "classical",
    domain: opt.DomainFile = None,
    budget: opt.Budget = DEFAULT_BUDGET,
    seed: opt.Seed = 0,
    accounting: opt.Accounting = "unique",
    max_steps: opt.MaxSteps = None,
    model: opt.Model = None,
    cache: opt.Cache = "on",
    api_base: opt.ApiBase = None,
    api_key: opt.ApiKey = None,
    temperature: opt.Temperature = None,
    render: opt.Render = None,
    option: opt.PlannerOption = None,
    action_order: opt.ActionOrder = "sorted",
    trace: Annotated[Path | None, typer.Option("--trace", help="Write the full trace as JSON to this file.")] = None,
    json_out: opt.Json = False,
    timeout: opt.Timeout = None,
    deadline: opt.Deadline = None,
    world: opt.World = "auto",
) -> None:
    """Solve one problem and report success, WMQ and the plan."""
    from rich.console import Console

    from qplan.bench.run import RunOptions, run_planner
    from qplan.cli.display import LiveTrace, summary_table
    from qplan.cli.writable import check_writable
    from qplan.core.oracle import POLICIES
    from qplan.domains.load import load_problem
    from qplan.llm.client import CACHE_MODES
    from qplan.planners import registry

    opt.choice(accounting, POLICIES, "accounting policy")
    opt.choice(cache, CACHE_MODES, "cache mode")
    planner_options = opt.planner_options(option, temperature, render)
    # An unknown name, option or missing model fails before any file is read.
    reason = registry.create(planner, planner_options).cannot_run(None, model)
    if reason:
        raise UsageError(reason)
    if trace is not None:
        check_writable(trace, "--trace")  # before any model call is paid for
    from qplan.domains.backends import WORLDS

    opt.choice(world, WORLDS, "world model")
    from qplan.domains.bounds import LoadLimits

    loaded = load_problem(problem, domain, world, LoadLimits(deadline_s=deadline))
    console = Console()
    live = None
    if not json_out and console.is_terminal:
        console.print(f"{problem} with {planner}", highlight=False, markup=False)
        live = LiveTrace(console, budget)
    run_options = RunOptions(budget=budget, seed=seed, accounting=accounting,
                             max_steps=opt.max_steps_for(max_steps, model), model=model,
                             cache=cache, api_base=api_base, api_key=api_key, planner_options=planner_options,
                             action_order=action_order, timeout_s=timeout, deadline_s=deadline)
    result, run_trace = run_planner(loaded, planner, run_options, listener=live)

    trace_error = None
    if trace is not None:
        from qplan.llm.secrets import redact

        try:
            trace.parent.mkdir(parents=True, exist_ok=True)
            trace.write_text(redact(run_trace.model_dump_json(indent=1)) + "\n")
        except OSError as exc:  # the result is still printed below
            trace_error = f"could not write the trace to {trace}: {exc.strerror}"
    if result.failure_mode == "auth" and not json_out:  # nothing was run: no result line, only why
        raise fail(f"not solved: {result.error}", 2)
    if json_out:
        sys.stdout.write(result.model_dump_json() + "\n")
    elif console.is_terminal:
        console.print(summary_table(result))
        if result.plan:
            console.print("\n".join(f"  {i}. {a}" for i, a in enumerate(result.plan, 1)), highlight=False)
    else:
        print(f"{result.status} success={str(result.success).lower()} wmq={result.wmq} "
              f"budget={result.budget} plan_length={result.plan_length} plan_cost={result.plan_cost} "
              f"world={result.world_model} world_s={result.world_s:.3f} llm_s={result.llm_s:.3f}")
        for action in result.plan:
            print(action)
    if trace_error:
        raise fail(trace_error, 2)
    if result.failure_mode == "auth":
        raise fail(f"not solved: {result.error}", 2)
    if not result.success:
        reason = result.error or result.status
        if result.status == "budget_exhausted" and not result.error:
            reason = f"budget exhausted: {result.wmq} queries against a budget of {result.budget}"
        raise fail(f"not solved: {reason}", 1)
    # The run result is on stdout; a solved run exits 0.
