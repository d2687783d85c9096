"""Runs on this machine: threads for runs that wait on a model, worker processes for the rest.

At most ``--jobs`` runs are in flight in all, whatever mix of the two. Worker processes are
spawned (not forked: the driver holds threads and SQLite handles), ignore Ctrl-C, and end
with the bench however it ends (qplan.bench.signals).
"""

from __future__ import annotations

import multiprocessing
import os
import queue
import threading
from concurrent.futures import ProcessPoolExecutor
from contextlib import ExitStack

from qplan.bench import signals
from qplan.bench.executors.base import Finished, limits_of
from qplan.bench.job import Job, run_job
from qplan.bench.plan import BenchConfig
from qplan.llm.rate_limits import LocalLimiter, installed


class LocalExecutor:
    name = "local"

    def __init__(self, config: BenchConfig):
        self.capacity = max(1, config.jobs)
        self.lost: str | None = None
        self._limits = limits_of(config)
        self._finished: queue.Queue = queue.Queue()
        self._pool: ProcessPoolExecutor | None = None
        self._stack = ExitStack()

    def start(self) -> None:
        # Threads of this process are all the bench's model callers: one ledger in memory suffices.
        self._stack.enter_context(installed(LocalLimiter(self._limits) if self._limits.active else None))

    def submit(self, job: Job) -> None:
        if job.spec.threaded:
            threading.Thread(target=self._in_thread, args=(job,), daemon=True).start()
            return
        if self._pool is None:
            self._pool = ProcessPoolExecutor(max_workers=self.capacity, mp_context=multiprocessing.get_context("spawn"),
                                             initializer=signals.worker_init, initargs=(os.getpid(),))
        future = self._pool.submit(run_job, job)
        future.add_done_callback(lambda f, j=job: self._finished.put((j, f.exception(), _value(f))))

    def _in_thread(self, job: Job) -> None:
        try:
            self._finished.put((job, None, run_job(job)))
        except BaseException as exc:  # handed to the driver's thread, which raises it
            self._finished.put((job, exc, None))

    def wait(self, timeout: float) -> list[Finished]:
        try:
            items = [self._finished.get(timeout=timeout)]
        except queue.Empty:
            return []
        while True:
            try:
                items.append(self._finished.get_nowait())
            except queue.Empty:
                break
        out = []
        for job, error, payload in items:
            if error is not None:
                raise error  # a bug, not a run's failure: it stops the bench here as anywhere
            out.append(Finished(job.spec, payload))
        return out

    def cancel(self) -> None:
        """Stop worker processes now; threads are daemons and are dropped with the process."""
        if self._pool is not None:
            for process in list(getattr(self._pool, "_processes", {}).values()):
                process.terminate()
            self._pool.shutdown(wait=False, cancel_futures=True)
            self._pool = None

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None
        self._stack.close()


def _value(future):
    return None if future.exception() is not None else future.result()
