"""The interface between the driver and an executor, and what an executor hands back."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from qplan.bench.job import Job
from qplan.bench.plan import BenchConfig, RunSpec
from qplan.llm.rate_limits import Limits


@dataclass
class Finished:
    """A job the executor is done with: its payload (``run_job``'s), or why it could not bring
    the run back (an infrastructure error: the worker or the cluster was lost)."""

    spec: RunSpec
    payload: dict | None = None
    error: str | None = None
    attempts: int = 1
    submitted: float | None = None  # wall-clock times, for remote runs' timing figures
    received: float | None = None


class Executor(Protocol):
    name: str
    capacity: int  # runs in flight at most; known once started
    lost: str | None  # set when the executor itself is gone (a cluster that went away): why

    def start(self) -> None:
        """Be ready to take jobs (connect to a cluster); fail before the driver writes anything."""

    def submit(self, job: Job) -> None: ...

    def wait(self, timeout: float) -> list[Finished]:
        """The jobs that finished, waiting up to ``timeout`` seconds for the first one."""

    def cancel(self) -> None:
        """Discard every job in flight (the bench was interrupted)."""

    def close(self) -> None: ...


def limits_of(config: BenchConfig) -> Limits:
    return Limits(concurrency=config.concurrency, rpm=config.rpm, tpm=config.tpm)
