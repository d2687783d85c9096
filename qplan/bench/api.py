"""The Python API, re-exported as ``qplan.solve``, ``qplan.bench`` and ``qplan.load_results``:
what ``qplan solve`` and ``qplan bench`` do, as functions.

Everything returns the records the command line writes (:class:`qplan.core.records.RunResult`),
so results made here and results read from a run folder are the same objects. See
docs/python-api.md for a world model and a planner written from scratch.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path

from qplan.core.defaults import DEFAULT_BUDGET
from qplan.core.records import RunResult, Trace


def _problem(problem, domain, world: str):
    """A LoadedProblem from a path, a URL, a plugin URI, or a world-model object."""
    from qplan.core.problem import LoadedProblem
    from qplan.domains.load import load_problem

    if isinstance(problem, LoadedProblem):
        return problem
    if isinstance(problem, str | Path):
        return load_problem(problem, domain, world)
    from qplan.domains.plugins import CORE_METHODS

    missing = [m for m in CORE_METHODS if not callable(getattr(problem, m, None))]
    if missing:
        from qplan.core.errors import UsageError

        raise UsageError(f"{type(problem).__name__} is neither a problem path nor a world model "
                         f"(it lacks {', '.join(missing)})")
    name = str(getattr(problem, "name", type(problem).__name__))
    optimal = getattr(problem, "optimal_length", None)
    return LoadedProblem(world=problem, key=f"{name}/in-memory", domain_name=name,
                         problem_path=Path(f"{name}.in-memory"), domain_path=None,
                         optimal_length=optimal if isinstance(optimal, int) else None,
                         kind="world", backend=type(problem).__name__)


def _planner_name(planner) -> str:
    if isinstance(planner, str):
        return planner
    from qplan.planners.registry import register

    return register(planner).name


def solve(problem, planner="bfs", *, model: str | None = None, budget: int | None = DEFAULT_BUDGET,
          seed: int = 0, options: Mapping[str, object] | None = None, domain: str | Path | None = None,
          world: str = "auto", accounting: str = "unique", max_steps: int | None = None,
          trace: str | Path | None = None, **run_options) -> RunResult:
    """Solve one problem with one planner, as ``qplan solve`` does.

    ``problem``: a problem file, a served world's URL (``http://HOST:PORT``), a world plugin's
    URI, or any object implementing the world-model protocol. ``planner``: a registered name
    or a :class:`qplan.planners.base.Planner` subclass. ``trace``: where to write the trace
    (JSON); ``solve_with_trace`` returns it instead. Other keywords go to
    :class:`qplan.bench.run.RunOptions` (``cache``, ``api_base``, ``timeout_s``, ...).
    """
    result, run_trace = solve_with_trace(problem, planner, model=model, budget=budget, seed=seed, options=options,
                                         domain=domain, world=world, accounting=accounting, max_steps=max_steps,
                                         **run_options)
    if trace is not None:
        path = Path(trace)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(run_trace.model_dump_json(indent=1) + "\n")
    return result


def solve_with_trace(problem, planner="bfs", *, model: str | None = None, budget: int | None = DEFAULT_BUDGET,
                     seed: int = 0, options: Mapping[str, object] | None = None, domain=None, world: str = "auto",
                     accounting: str = "unique", max_steps: int | None = None,
                     **run_options) -> tuple[RunResult, Trace]:
    """As :func:`solve`, returning the run's trace beside its result."""
    from qplan.bench.run import RunOptions, run_planner
    from qplan.llm.context import default_max_steps

    loaded = _problem(problem, domain, world)
    name = _planner_name(planner)
    opts = RunOptions(budget=budget, seed=seed, accounting=accounting, model=model,
                      max_steps=max_steps if max_steps is not None else default_max_steps(model),
                      planner_options=dict(options or {}), **run_options)
    return run_planner(loaded, name, opts)


def bench(problems: Iterable[str | Path], planners: str | Iterable[str], out: str | Path, *,
          model: str | None = None, seeds: Iterable[int] = (0,), budget: int | None = DEFAULT_BUDGET,
          jobs: int = 0, options: Mapping[str, object] | None = None, executor: str = "local",
          **config) -> list[RunResult]:
    """Run every planner on every problem with every seed into ``out``, as ``qplan bench`` does
    (resumable: calling it again runs only what is missing), and return the folder's results.

    Planners are named (registered or from plugins): runs may execute in other processes.
    Other keywords go to :class:`qplan.bench.plan.BenchConfig` (``world``, ``ray_address``, ...).
    """
    from qplan.bench import executors
    from qplan.bench.driver import Bench
    from qplan.bench.plan import BenchConfig
    from qplan.llm.context import default_max_steps

    names = [p.strip() for p in planners.split(",")] if isinstance(planners, str) else list(planners)
    config.setdefault("max_steps", default_max_steps(model))
    cfg = BenchConfig(problems=[str(p) for p in problems], planners=[n for n in names if n], out=Path(out),
                      model=model, seeds=list(seeds), budget=budget, jobs=jobs,
                      planner_options=dict(options or {}), executor=executor,
                      command=["qplan.bench", "(Python API)"], **config)
    executors.check(cfg)
    outcome = Bench(cfg).run()
    if outcome.interrupted:
        raise KeyboardInterrupt
    return load_results(out)


def load_results(path: str | Path, latest: bool = True) -> list[RunResult]:
    """The results of a run folder (or a ``results.jsonl``): one per run when ``latest``
    (a retried run's last row), else every row as written."""
    from qplan.bench.keys import latest_per_run
    from qplan.bench.results import iter_results
    from qplan.core.errors import InputFileError

    path = Path(path)
    file = path / "results.jsonl" if path.is_dir() else path
    if not file.is_file():
        raise InputFileError(f"no results at {file}")
    rows = list(iter_results(file))
    return latest_per_run(rows) if latest else rows
