"""qplan bench: planners x problems x seeds into a resumable run folder."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer

from qplan.cli import options as opt
from qplan.cli.errors import clean_exit, fail
from qplan.core.errors import UsageError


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
    problems: Annotated[list[Path], typer.Argument(help="Problem files or folders (PlanBench folders work too).")],
    planner: Annotated[str, typer.Option("--planner", "-p", help="Planners, comma-separated; see 'qplan planners'.")],
    out: Annotated[Path, typer.Option("--out", help="Run folder: results.jsonl, traces/, run.json.")] = Path("runs/bench"),
    model: opt.Model = None,
    budget: opt.Budget = 20,
    seeds: Annotated[str, typer.Option("--seeds", help="Seeds, comma-separated, e.g. 1,2,3.")] = "0",
    jobs: Annotated[int | None, typer.Option("--jobs", "-j", min=1, help="Runs at once (default 1; with --executor ray, twice the cluster's CPUs).")] = None,
    max_cost: Annotated[float | None, typer.Option("--max-cost", min=0, help="Stop starting runs past this many USD.")] = None,
    cache: opt.Cache = "on",
    dry_run: Annotated[bool, typer.Option("--dry-run", help="Count the runs (and estimate tokens and cost), run nothing.")] = False,
    domain: opt.DomainFile = None,
    accounting: opt.Accounting = "unique",
    max_steps: opt.MaxSteps = 20,
    api_base: opt.ApiBase = None,
    temperature: opt.Temperature = None,
    render: opt.Render = None,
    option: opt.PlannerOption = None,
    executor: Annotated[str, typer.Option("--executor", help="Where runs execute: local (threads and processes here) or ray.")] = "local",
    ray_address: Annotated[str | None, typer.Option("--ray-address", help="Ray cluster: auto, HOST:6379 or ray://HOST:10001 (default: start Ray here for the bench).")] = None,
    ray_runtime_env: Annotated[str | None, typer.Option("--ray-runtime-env", help="Ray runtime_env for the workers: JSON text or a .json file.")] = None,
    retries: Annotated[int, typer.Option("--retries", min=0, help="With Ray: retries of a run whose worker died before it counts as an infrastructure error.")] = 3,
    concurrency: Annotated[int | None, typer.Option("--concurrency", min=1, help="Model calls in flight per provider, across all workers.")] = None,
    rpm: Annotated[int | None, typer.Option("--rpm", min=1, help="Requests per minute per provider, across all workers.")] = None,
    tpm: Annotated[int | None, typer.Option("--tpm", min=1, help="Tokens per minute per provider, across all workers.")] = None,
) -> None:
    """Run every planner on every problem with every seed; rerun the same command to resume."""
    from qplan.bench import executors
    from qplan.bench.runner import Bench, BenchConfig, plan_runs
    from qplan.core.oracle import POLICIES
    from qplan.llm.client import CACHE_MODES

    opt.choice(accounting, POLICIES, "accounting policy")
    opt.choice(cache, CACHE_MODES, "cache mode")
    config = BenchConfig(
        problems=[str(p) for p in problems], planners=[p.strip() for p in planner.split(",") if p.strip()], out=out,
        model=model, seeds=_ints(seeds), budget=budget, accounting=accounting, max_steps=max_steps, jobs=jobs or 0,
        cache=cache, api_base=api_base, planner_options=opt.planner_options(option, temperature, render),
        max_cost=max_cost, domain=str(domain) if domain else None, command=["qplan", *sys.argv[1:]],
        executor=executor, ray_address=ray_address, ray_runtime_env=_runtime_env(ray_runtime_env), retries=retries,
        concurrency=concurrency, rpm=rpm, tpm=tpm)
    executors.check(config)
    if dry_run:
        _dry_run(config, plan_runs(config))
        return
    from qplan.cli.progress import BenchProgress

    progress = BenchProgress()
    with progress:
        outcome = Bench(config).run(on_result=progress.update, on_start=progress.start)
    tally = outcome.tally
    summary = (f"{tally.done} runs finished ({tally.skipped} already done), {tally.successes} successes, "
               f"mean WMQ {tally.mean_wmq:.2f}; results in {outcome.results_path}")
    print(summary)
    if outcome.interrupted:
        raise fail(f"interrupted: {tally.done} finished runs kept, runs in flight discarded; "
                   f"rerun the same command to resume", 130)
    if outcome.infra_errors:
        raise fail(f"{outcome.infra_errors} runs failed on the cluster (worker lost {retries + 1} times; see "
                   f"{Path(config.out) / executors.INFRA_ERRORS}); rerun the same command to retry them", 1)
    if outcome.stopped_for_cost:
        raise fail(f"stopped starting runs: cost ${tally.cost:.4f} would pass --max-cost {max_cost}; "
                   "rerun with a higher cap to continue", 1)


def _dry_run(config, runs) -> None:
    from qplan.bench.results import ResultsFile

    done = ResultsFile(Path(config.out) / "results.jsonl").done_keys()
    left = [r for r in runs if r.key not in done]
    print(f"{len(runs)} runs ({len(runs) - len(left)} already in {config.out}), {len(left)} to run")
    if not config.model or not left:
        return
    from qplan.bench.estimate import estimate

    models = list(dict.fromkeys(r.model for r in left if r.model))
    pairs = [(m, row) for m in models for row in estimate([r for r in left if r.model in (m, None)], m)]
    rows = [row for _, row in pairs]
    for model, row in pairs:
        cost = "price unknown" if row.cost_usd is None else f"~${row.cost_usd:.2f}"
        label = row.planner if len(models) < 2 else f"{row.planner} ({model})"
        print(f"  {label}: {row.runs} runs, ~{row.prompt_tokens / 1e3:.0f}k prompt + "
              f"~{row.completion_tokens / 1e3:.0f}k completion tokens, {cost}")
    known = [r.cost_usd for r in rows if r.cost_usd is not None]
    if known:
        print(f"  total ~${sum(known):.2f} (rough: first prompts on a sample x typical calls per run)")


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
