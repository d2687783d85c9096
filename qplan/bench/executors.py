"""Where the runs of a bench execute: here (``local``) or as Ray tasks (``ray``).

Whatever executes them, the driver -- the ``qplan bench`` process -- is the only writer of
``results.jsonl``, ``traces/`` and ``run.json``: executors hand finished runs back and
``finish`` records them, so resuming, progress, ``--max-cost`` and Ctrl-C do not depend on
the executor. A remote run gets its problem as text (``ShippedProblem``), never a path to
open, so no filesystem needs to be shared with the driver.
"""

from __future__ import annotations

import dataclasses
import json
import os
import socket
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from qplan.bench.results import write_json_atomic
from qplan.core.errors import InputFileError, QplanError, UsageError
from qplan.core.records import RunResult
from qplan.llm.rate_limits import Limits, LocalLimiter, installed

EXECUTORS = ("local", "ray")
INFRA_ERRORS = "infra_errors.jsonl"


def limits_of(config) -> Limits:
    return Limits(concurrency=config.concurrency, rpm=config.rpm, tpm=config.tpm)


def check(config) -> None:
    """Executor options that do not go together, refused before any run."""
    if config.executor not in EXECUTORS:
        raise UsageError(f"unknown executor {config.executor!r}; choose from {', '.join(EXECUTORS)}")
    if config.executor != "ray" and (config.ray_address or config.ray_runtime_env):
        raise UsageError("--ray-address and --ray-runtime-env need --executor ray")
    if config.executor == "ray" and config.ray_address:
        from qplan.bench.ray_executor import check_reachable  # no Ray import: a socket suffices

        check_reachable(config.ray_address)


def run(bench, todo, tally, outcome, on_result) -> None:
    """Execute ``todo`` with the bench's executor; finished runs reach ``on_result``."""
    config = bench.config
    check(config)
    if config.executor == "ray":
        from qplan.bench.ray_executor import run_on_ray

        run_on_ray(bench, todo, tally, outcome, on_result)
        return
    limits = limits_of(config)
    # Threads of this process are all the bench's model callers: one ledger in memory suffices.
    with installed(LocalLimiter(limits) if limits.active else None):
        bench._loop(todo, tally, outcome, on_result)


# -- the problem, as text --------------------------------------------------------------------


@dataclass(frozen=True)
class ShippedProblem:
    """A problem file's text and what the driver knows about it (its optimal length is read
    from files beside it, which a worker does not have)."""

    key: str  # as the driver names it in results ("blocksworld/p001.pddl")
    folder: str
    name: str
    text: str
    optimal_length: int | None
    domain_name: str | None  # the domain's file name; its text travels separately, once
    named: str | None = None  # plugins: a served world's URL or a plugin's URI, opened on the worker


def ship(spec) -> tuple[ShippedProblem, str | None]:
    """The problem of a run and its domain's text, read on the driver."""
    from qplan.bench.served_runs import by_name
    from qplan.domains.load import known_optimal_length, problem_key

    if by_name(spec.problem_path):  # plugins: shipped as its name, not as text
        return ShippedProblem(key=spec.problem_path, folder=spec.domain or "served", name="", text="",
                              optimal_length=None, domain_name=None, named=spec.problem_path), None
    path = Path(spec.problem_path)
    if not path.exists() and path.with_suffix(".json").is_file():
        path = path.with_suffix(".json")  # a cooking task named without its suffix
    try:
        text = path.read_text(encoding="utf-8")
        domain_text = Path(spec.domain_path).read_text(encoding="utf-8") if spec.domain_path else None
    except OSError as exc:
        raise InputFileError(f"cannot read {exc.filename}: {exc.strerror}") from None
    shipped = ShippedProblem(key=problem_key(path), folder=path.parent.name or "problems", name=path.name, text=text,
                             optimal_length=_optimal(path, known_optimal_length),
                             domain_name=Path(spec.domain_path).name if spec.domain_path else None)
    return shipped, domain_text


def _optimal(path: Path, known_optimal_length) -> int | None:
    if path.suffix == ".json":
        try:
            value = json.loads(path.read_text()).get("optimal_length")
        except (OSError, ValueError, AttributeError):
            return None
        return int(value) if value is not None else None
    return known_optimal_length(path)


def run_shipped(spec, shipped: ShippedProblem, domain_text: str | None, shared: dict,
                store=None) -> dict:
    """One run on a worker, from text: the result and trace as JSON, plus when it ran."""
    from qplan.bench.run import run_planner
    from qplan.bench.runner import error_result, run_options
    from qplan.domains.load import load_problem

    if shipped.named is not None:  # plugins: a served world or a plugin's URI
        from qplan.bench.served_runs import run_named

        return run_named(spec, shipped, shared, run_options(spec, shared, store), error_result)
    started = time.time()
    with tempfile.TemporaryDirectory(prefix="qplan-run-") as tmp:
        folder = Path(tmp) / "problem" / shipped.folder
        folder.mkdir(parents=True)
        problem_file = folder / shipped.name
        problem_file.write_text(shipped.text, encoding="utf-8")
        domain_file = None
        if domain_text is not None:
            domain_file = Path(tmp) / "domain" / (shipped.domain_name or "domain.pddl")
            domain_file.parent.mkdir()
            domain_file.write_text(domain_text, encoding="utf-8")
        options = run_options(spec, shared, store)
        trace_json = None
        domain = shipped.folder
        try:
            problem = load_problem(problem_file, domain_file, shared.get("world", "auto"))
            problem = dataclasses.replace(problem, key=shipped.key, optimal_length=shipped.optimal_length)
            domain = problem.domain_name
            result, trace = run_planner(problem, spec.planner, options)
        except QplanError as exc:
            # As locally: an error inside one run (a missing local model) is that run's, not the bench's.
            result = error_result(spec, shipped.key, domain, None, shared, str(exc).replace(tmp, "<worker>"))
        else:
            # The run happened in a scratch folder; record it under the driver's paths.
            result.problem_path = spec.problem_path
            trace.config["problem_path"] = spec.problem_path
            trace.config["domain_path"] = spec.domain_path
            trace_json = trace.model_dump_json()
    return {"result": result.model_dump_json(), "trace": trace_json, "started": started,
            "ended": time.time(), "pid": os.getpid(), "host": socket.gethostname()}


# -- back on the driver ----------------------------------------------------------------------


def finish(bench, spec, payload: dict, tally, on_result) -> RunResult:
    """Record a run a worker finished: its trace, then its result line."""
    from qplan.bench.runner import trace_file

    result = RunResult.model_validate_json(payload["result"])
    if payload.get("trace"):
        write_json_atomic(bench.out / trace_file(spec), payload["trace"] + "\n")
        result.trace_file = trace_file(spec)
    bench.results.append(result)
    tally.add(result)
    if on_result:
        on_result(result, tally)
    return result


def record_infra_error(bench, spec, error: str, attempts: int) -> None:
    """A run the executor could not bring back (its worker kept dying): kept out of
    ``results.jsonl`` -- so a rerun tries it again and nothing is counted twice -- and
    written, with why, to ``infra_errors.jsonl``."""
    line = json.dumps({"key": spec.key, "planner": spec.planner, "model": spec.model, "seed": spec.seed,
                       "problem_path": spec.problem_path, "error": " ".join(error.split())[:2000],
                       "attempts": attempts, "at": time.strftime("%Y-%m-%dT%H:%M:%S")}, sort_keys=True)
    with (bench.out / INFRA_ERRORS).open("a", encoding="utf-8") as handle:
        handle.write(line + "\n")
        handle.flush()
        os.fsync(handle.fileno())
