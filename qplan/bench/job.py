"""One run of a bench as a job: what a worker is given, and the one function that runs it.

A job carries its problem as text (``ShippedProblem``), never a path to open, so a worker
needs no filesystem shared with the driver, wherever it runs: a thread or process here, or a
Ray worker on another node. ``run_job`` is the only code that runs a job, for every executor;
it returns the result and trace as JSON, and the driver alone writes them.
"""

from __future__ import annotations

import json
import os
import socket
import tempfile
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import qplan
from qplan.bench.plan import RunSpec, planner_options_for
from qplan.bench.run import RunOptions, run_planner
from qplan.core.errors import InputFileError, QplanError, WorldServiceError
from qplan.core.records import RunResult
from qplan.core.settings import RunSettings
from qplan.planners import registry


@dataclass(frozen=True)
class ShippedProblem:
    """A problem file's text and what the driver knows about it (its optimal length is read
    from files beside it, which a worker does not have)."""

    key: str  # as the driver names it in results ("blocksworld/p001.pddl")
    folder: str
    name: str
    text: str
    optimal_length: int | None
    domain_name: str | None  # the domain's file name
    domain_text: str | None = None
    named: str | None = None  # a served world's URL or a plugin's URI: opened by the worker itself


@dataclass(frozen=True)
class Job:
    spec: RunSpec
    problem: ShippedProblem
    settings: dict  # RunSettings as JSON-ready data
    api_key: str | None = field(default=None, repr=False)  # passed to the run, never written

    def to_json(self) -> dict:
        return {"spec": asdict(self.spec), "problem": asdict(self.problem), "settings": self.settings,
                "api_key": self.api_key}

    @classmethod
    def from_json(cls, data: dict) -> Job:
        return cls(RunSpec(**data["spec"]), ShippedProblem(**data["problem"]), data["settings"], data.get("api_key"))


def make_job(spec: RunSpec, settings: RunSettings, api_key: str | None = None) -> Job:
    """The job of a run, with its problem read on the driver."""
    return Job(spec, ship(spec), settings.model_dump(mode="json"), api_key)


def by_name(problem_path: str) -> bool:
    """Whether the problem is named by a URL or a URI rather than a file the driver reads."""
    from qplan.core.urls import served_url

    return served_url(problem_path) is not None or (not Path(problem_path).exists() and ":" in problem_path)


def ship(spec: RunSpec) -> ShippedProblem:
    """The problem of a run and its domain's text, read on the driver (a served world or a
    plugin's URI travels as its name)."""
    from qplan.domains.load import known_optimal_length, problem_key

    if by_name(spec.problem_path):
        return ShippedProblem(key=spec.problem_path, folder=spec.domain or "served", name="", text="",
                              optimal_length=None, domain_name=None, named=spec.problem_path)
    path = Path(spec.problem_path)
    if not path.exists() and path.with_suffix(".json").is_file():
        path = path.with_suffix(".json")  # a cooking task named without its suffix
    try:
        text = path.read_text(encoding="utf-8")
        domain_text = Path(spec.domain_path).read_text(encoding="utf-8") if spec.domain_path else None
    except OSError as exc:
        raise InputFileError(f"cannot read {exc.filename}: {exc.strerror}") from None
    return ShippedProblem(key=problem_key(path), folder=path.parent.name or "problems", name=path.name, text=text,
                          optimal_length=_optimal(path, known_optimal_length),
                          domain_name=Path(spec.domain_path).name if spec.domain_path else None,
                          domain_text=domain_text)


def _optimal(path: Path, known_optimal_length) -> int | None:
    if path.suffix == ".json":
        try:
            value = json.loads(path.read_text()).get("optimal_length")
        except (OSError, ValueError, AttributeError):
            return None
        return int(value) if value is not None else None
    return known_optimal_length(path)


def trace_file(spec: RunSpec) -> str:
    """Where a run's trace goes, relative to the run folder (also recorded in its result)."""
    return f"traces/{spec.trace_name()}"


def run_options(job: Job, store=None) -> RunOptions:
    """The options of a job's run: the bench's settings, the ``-o`` options its planner has."""
    settings = RunSettings(**job.settings)
    options = planner_options_for(registry.spec(job.spec.planner), settings.planner_options)
    return RunOptions(**{**settings.model_dump(), "planner_options": options}, seed=job.spec.seed,
                      model=job.spec.model, api_key=job.api_key, llm_store=store)


def error_result(job: Job, domain: str, world: str | None, error: str) -> RunResult:
    """The result of a run that could not start (a usage error inside it, say a missing local
    model): that run's error, not the bench's."""
    spec, settings = job.spec, RunSettings(**job.settings)
    return RunResult(problem=job.problem.key, problem_path=spec.problem_path, domain=domain, planner=spec.planner,
                     model=spec.model, success=False, status="error", budget=settings.budget, seed=spec.seed,
                     accounting=settings.accounting, error=error, failure_mode="error",
                     qplan_version=qplan.__version__, problem_sha256=spec.problem_id or None,
                     max_steps=settings.max_steps, planner_options=dict(settings.planner_options), world_model=world)


def run_job(job: Job, store=None) -> dict:
    """Run one job in a scratch folder: the result and trace as JSON, and when and where it ran."""
    started = time.time()
    if job.problem.named is not None:
        result, trace_json = _run_named(job, store)
    else:
        result, trace_json = _run_from_text(job, store)
    return {"result": result.model_dump_json(), "trace": trace_json, "started": started, "ended": time.time(),
            "pid": os.getpid(), "host": socket.gethostname()}


def _run_named(job: Job, store) -> tuple[RunResult, str | None]:
    """A problem the worker opens by its name: it connects to the server, or asks its plugin."""
    from qplan.domains.bounds import LoadLimits
    from qplan.domains.load import load_problem

    shipped = job.problem
    try:
        options = run_options(job, store)
        problem = load_problem(shipped.named, None, options.world, LoadLimits(deadline_s=options.deadline_s))
        result, trace = run_planner(problem, job.spec.planner, options)
    except QplanError as exc:
        result = error_result(job, shipped.folder, None, str(exc))
        if isinstance(exc, WorldServiceError):  # the server is gone: retried on resume
            result.failure_mode = "infrastructure"
        return result, None
    result.trace_file = trace_file(job.spec)
    return result, trace.model_dump_json()


def _run_from_text(job: Job, store) -> tuple[RunResult, str | None]:
    from qplan.domains.bounds import LoadLimits
    from qplan.domains.load import load_problem

    shipped, spec = job.problem, job.spec
    with tempfile.TemporaryDirectory(prefix="qplan-run-") as tmp:
        folder = Path(tmp) / "problem" / shipped.folder
        folder.mkdir(parents=True)
        problem_file = folder / shipped.name
        problem_file.write_text(shipped.text, encoding="utf-8")
        domain_file = None
        if shipped.domain_text is not None:
            domain_file = Path(tmp) / "domain" / (shipped.domain_name or "domain.pddl")
            domain_file.parent.mkdir()
            domain_file.write_text(shipped.domain_text, encoding="utf-8")
        trace_json = None
        domain, world = shipped.folder, None
        try:
            options = run_options(job, store)
            # The run's --deadline bounds its grounding too, in whatever process it runs.
            problem = load_problem(problem_file, domain_file, options.world, LoadLimits(deadline_s=options.deadline_s))
            problem = replace(problem, key=shipped.key, optimal_length=shipped.optimal_length)
            domain, world = problem.domain_name, problem.backend
            result, trace = run_planner(problem, spec.planner, options)
        except QplanError as exc:
            # An error inside one run (a missing local model) is that run's, not the bench's.
            result = error_result(job, domain, world, str(exc).replace(tmp, "<worker>"))
        else:
            # The run happened in a scratch folder; record it under the driver's paths.
            result.problem_path = spec.problem_path
            result.problem_sha256 = spec.problem_id or result.problem_sha256
            result.trace_file = trace_file(spec)
            trace.config.problem_path = spec.problem_path
            trace.config.domain_path = spec.domain_path
            trace_json = trace.model_dump_json()
    return result, trace_json
