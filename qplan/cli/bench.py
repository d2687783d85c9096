"""qplan bench: planners x problems x seeds into a resumable run folder."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer

from qplan.cli import options as opt
from qplan.cli.errors import clean_exit, fail
from qplan.core.defaults import DEFAULT_BUDGET
from qplan.core.errors import UsageError
from qplan.core.words import count_of


def _ints(text: str) -> list[int]:
    try:
        values = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise UsageError(f"--seeds takes whole numbers separated by commas, not {text!r}") from None
    if not values:
        raise UsageError("--seeds is empty")
    return values


@clean_exit
def bench(
    problems: Annotated[list[Path], typer.Argument(help="Problem files or folders (PlanBench folders work too), "
                                                   "plugin URIs, or served worlds (http://HOST:PORT).")],
    planner: Annotated[str, typer.Option("--planner", "-p", help="Planners, comma-separated; see 'qplan planners'.")],
    out: Annotated[Path, typer.Option("--out", help="Run folder: results.jsonl, traces/, run.json.")] = Path("runs/bench"),
    model: opt.Model = None,
    budget: opt.Budget = DEFAULT_BUDGET,
    seeds: Annotated[str, typer.Option("--seeds", help="Seeds, comma-separated, e.g. 1,2,3.")] = "0",
    jobs: Annotated[int | None, typer.Option("--jobs", "-j", min=1, help="Runs at once (default 1; with --executor ray, twice the cluster's CPUs).")] = None,
    max_cost: Annotated[float | None, typer.Option("--max-cost", min=0, help="Stop starting runs past this many USD.")] = None,
    cache: opt.Cache = "on",
    dry_run: Annotated[bool, typer.Option("--dry-run", help="Count the runs (and estimate tokens and cost), run nothing.")] = False,
    domain: opt.DomainFile = None,
    accounting: opt.Accounting = "unique",
    max_steps: opt.MaxSteps = None,
    api_base: opt.ApiBase = None,
    api_key: opt.ApiKey = None,
    temperature: opt.Temperature = None,
    render: opt.Render = None,
    option: opt.PlannerOption = None,
    action_order: opt.ActionOrder = "sorted",
    timeout: opt.Timeout = None,
    deadline: opt.Deadline = None,
    retry_errors: Annotated[bool, typer.Option("--retry-errors/--no-retry-errors",
                                               help="On resume, rerun runs that ended in an infrastructure error "
                                                    "(model server, network, timeout).")] = True,
    world: opt.World = "auto",
    executor: Annotated[str, typer.Option("--executor", help="Where runs execute: local (threads and processes here) or ray.")] = "local",
    ray_address: Annotated[str | None, typer.Option("--ray-address", help="Ray cluster: auto, HOST:6379 or ray://HOST:10001 (default: start Ray here for the bench).")] = None,
    ray_runtime_env: Annotated[str | None, typer.Option("--ray-runtime-env", help="Ray runtime_env for the workers: JSON text or a .json file.")] = None,
    ray_connect_timeout: Annotated[float, typer.Option("--ray-connect-timeout", min=0.1, help="With Ray: seconds to wait for the cluster before giving up (nothing is written before it answers).")] = 60.0,
    retries: Annotated[int, typer.Option("--retries", min=0, help="With Ray: retries of a run whose worker died before it counts as an infrastructure error.")] = 3,
    concurrency: Annotated[int | None, typer.Option("--concurrency", min=1, help="Model calls in flight per provider, across all workers.")] = None,
    rpm: Annotated[int | None, typer.Option("--rpm", min=1, help="Requests per minute per provider, across all workers.")] = None,
    tpm: Annotated[int | None, typer.Option("--tpm", min=1, help="Tokens per minute per provider, across all workers.")] = None,
    optimal: Annotated[bool, typer.Option("--optimal", help="First compute the optimal plan lengths of the PDDL "
                                          "problems (as 'qplan optimal' does; cached beside them).")] = False,
    optimal_time_limit: Annotated[float, typer.Option("--optimal-time-limit", min=1,
                                                      help="Seconds per problem for --optimal.")] = 60.0,
) -> None:
    """Run every planner on every problem with every seed; rerun the same command to resume."""
    from qplan.bench import executors
    from qplan.bench.driver import INFRA_ERRORS, Bench
    from qplan.bench.plan import BenchConfig, plan_runs
    from qplan.core.oracle import POLICIES
    from qplan.llm.client import CACHE_MODES

    opt.choice(accounting, POLICIES, "accounting policy")
    opt.choice(cache, CACHE_MODES, "cache mode")
    from qplan.domains.backends import WORLDS

    opt.choice(world, WORLDS, "world model")
    from qplan.domains import bounds

    bounds.use(deadline_s=deadline)  # reading every problem first obeys --deadline per problem
    config = BenchConfig(
        problems=[str(p) for p in problems], planners=[p.strip() for p in planner.split(",") if p.strip()], out=out,
        model=model, seeds=_ints(seeds), budget=budget, accounting=accounting,
        max_steps=opt.max_steps_for(max_steps, model), jobs=jobs or 0,
        cache=cache, api_base=api_base, planner_options=opt.planner_options(option, temperature, render),
        max_cost=max_cost, domain=str(domain) if domain else None, world=world, command=_command(),
        action_order=action_order, timeout_s=timeout, deadline_s=deadline, retry_errors=retry_errors,
        api_key=api_key, executor=executor, ray_address=ray_address, ray_runtime_env=_runtime_env(ray_runtime_env),
        retries=retries, ray_connect_timeout_s=ray_connect_timeout, concurrency=concurrency, rpm=rpm, tpm=tpm)
    executors.check(config)
    if dry_run:
        _dry_run(config, plan_runs(config))
        return
    if optimal:
        from qplan.cli.optimal import compute

        compute([p for p in problems if "://" not in str(p) and ":/" not in str(p)], optimal_time_limit,
                domain)
    from qplan.cli.progress import BenchProgress

    progress = BenchProgress()
    from qplan.core.errors import WorldServiceError

    try:
        with progress:
            outcome = Bench(config).run(on_result=progress.update, on_start=progress.start,
                                        on_launch=progress.launch)
    except WorldServiceError as exc:  # a served world went away between runs
        raise fail(f"{exc}; the finished runs are kept: rerun the same command to resume", exc.exit_code) from None
    tally = outcome.tally
    if tally.done == 0 and tally.skipped == tally.total and not outcome.interrupted:
        print(f"nothing left to run: all {count_of(tally.total, 'run')} are already in {outcome.results_path}")
    else:
        print(f"{count_of(tally.done, 'run')} finished ({tally.skipped} already done), "
              f"{count_of(tally.successes, 'success', 'successes')}"
              + (f", mean WMQ {tally.mean_wmq:.2f}" if tally.done else "") + f"; results in {outcome.results_path}")
    if outcome.interrupted:
        what = "terminated" if outcome.signal else "interrupted"
        code = 128 + outcome.signal if outcome.signal else 130
        fail(f"{what}: {count_of(tally.done, 'finished run')} kept, runs in flight discarded; "
             f"rerun the same command to resume", code)
        _exit_now(code)
    if outcome.stopped_for_auth:
        raise fail(f"stopped starting runs: {outcome.stopped_for_auth}", 2)
    if outcome.executor_lost:
        raise fail(f"the Ray session ended under the bench ({outcome.executor_lost}); "
                   f"{count_of(tally.done, 'finished run')} kept, {count_of(outcome.infra_errors, 'run')} in flight "
                   "lost; rerun the same command to resume", 1)
    if outcome.infra_errors:
        raise fail(f"{outcome.infra_errors} runs failed on the cluster (worker lost {retries + 1} times; see "
                   f"{Path(config.out) / INFRA_ERRORS}); rerun the same command to retry them", 1)
    if outcome.stopped_for_cost:
        raise fail(f"stopped starting runs: cost ${tally.cost:.4f} would pass --max-cost {max_cost}; "
                   "rerun with a higher cap to continue", 1)
    if outcome.infrastructure_errors:
        raise fail(f"{outcome.infrastructure_errors} runs ended in an infrastructure error (model server, world "
                   "server, network or deadline); rerun the same command to retry them", 1)


def _command() -> list[str]:
    """The command line for run.json, with any --api-key value left out."""
    out, hide = ["qplan"], False
    for word in sys.argv[1:]:
        if hide:
            out.append("[redacted]")
            hide = False
        elif word == "--api-key":
            out.append(word)
            hide = True
        elif word.startswith("--api-key="):
            out.append("--api-key=[redacted]")
        else:
            out.append(word)
    return out


def _exit_now(code: int) -> None:
    """Leave at once, past the interpreter's shutdown.

    Runs in flight in threads may be inside the local model's C code; tearing the interpreter
    down under them crashes the process (exit 139) after every result has been written. The
    results file is fsynced per run and run.json is written, so only the streams need flushing.
    """
    import os
    import threading

    sys.stdout.flush()
    sys.stderr.flush()
    if threading.active_count() > 1:
        os._exit(code)
    raise typer.Exit(code)


def _dry_run(config, runs) -> None:
    from qplan.bench.driver import resume_state

    _, left = resume_state(config, runs)  # settings the folder would refuse are refused here too
    print(f"{len(runs)} runs ({len(runs) - len(left)} already in {config.out}), {len(left)} to run")
    if not config.model or not left:
        return
    from qplan.bench.estimate import estimate

    models = list(dict.fromkeys(r.model for r in left if r.model))
    pairs = [(m, row) for m in models
             for row in estimate([r for r in left if r.model in (m, None)], m, config.max_steps)]
    rows = [row for _, row in pairs]
    for model, row in pairs:
        cost = "price unknown" if row.cost_usd is None else f"~${row.cost_usd:.2f}"
        label = row.planner if len(models) < 2 else f"{row.planner} ({model})"
        print(f"  {label}: {row.runs} runs, ~{_thousands(row.prompt_tokens)} prompt + "
              f"~{_thousands(row.completion_tokens)} completion tokens, {cost}")
    known = [r.cost_usd for r in rows if r.cost_usd is not None]
    if known:
        print(f"  total ~${sum(known):.2f} (rough: first prompts on a sample x typical calls per run)")


def _thousands(tokens: float) -> str:
    return f"{tokens / 1e3:.1f}k" if tokens < 10_000 else f"{tokens / 1e3:.0f}k"


def _runtime_env(text: str | None) -> dict | None:
    """``--ray-runtime-env``: JSON text, or the name of a JSON file."""
    import json

    if not text:
        return None
    source = text
    if not text.lstrip().startswith(("{", "[")):
        path = Path(text)
        if not path.is_file():
            raise UsageError(f"--ray-runtime-env takes JSON text or a JSON file; no file {text}")
        source = path.read_text()
    try:
        value = json.loads(source)
    except ValueError as exc:
        raise UsageError(f"--ray-runtime-env is not valid JSON: {exc}") from None
    if not isinstance(value, dict):
        raise UsageError("--ray-runtime-env must be a JSON object")
    return value
