"""Where the runs of a bench execute, behind one small interface.

The driver (qplan.bench.driver) owns the loop -- what to start next, the budget, Ctrl-C, the
files. An executor only does three things with the jobs it is handed: ``submit`` one,
``wait`` for finished ones, and ``cancel`` those in flight. Adding an executor (Dask, Slurm)
is a class with those methods and a line in ``create``; the driver does not change.

Every executor runs a job with the same function, ``qplan.bench.job.run_job``, and hands back
its payload untouched; it never writes a result, a trace or ``run.json``.
"""

from __future__ import annotations

from qplan.bench.executors.base import Executor, Finished
from qplan.bench.plan import BenchConfig, RunSpec
from qplan.core.errors import UsageError

__all__ = ["EXECUTORS", "Executor", "Finished", "check", "create"]

EXECUTORS = ("local", "ray")


def check(config: BenchConfig) -> None:
    """Executor options that do not go together, refused before any run."""
    if config.executor not in EXECUTORS:
        raise UsageError(f"unknown executor {config.executor!r}; choose from {', '.join(EXECUTORS)}")
    if config.executor != "ray" and (config.ray_address or config.ray_runtime_env):
        raise UsageError("--ray-address and --ray-runtime-env need --executor ray")
    if config.executor == "ray" and config.ray_address:
        from qplan.bench.executors.on_ray import check_reachable  # no Ray import: a socket suffices

        check_reachable(config.ray_address)


def create(config: BenchConfig, runs: list[RunSpec]) -> Executor:
    check(config)
    if config.executor == "ray":
        from qplan.bench.executors.on_ray import RayExecutor

        return RayExecutor(config, needs_store=any(r.threaded for r in runs))
    from qplan.bench.executors.local import LocalExecutor

    return LocalExecutor(config)
