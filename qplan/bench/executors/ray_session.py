"""A Ray driver session: jobs submitted as Ray tasks, finished ones collected; Ray imported here only.

The session normally lives in a process of its own (``python -m
qplan.bench.executors.ray_session``), started and spoken to by ``on_ray.RayExecutor`` over two
pipes: Ray's driver core can abort its process (a head that goes away, a cancellation race
inside Ray), and in a child process that costs the bench nothing it has recorded. The
session never cancels a task: ``ray.cancel`` can race a task that is just finishing and
abort the driver ("Tried to complete task that was not pending"). Runs in flight are
discarded by ending the session instead: its tasks die with the job (and a Ray started for
the bench with it).

Two actors serve the workers, owned by the session and gone with it:

- ``StoreActor`` owns the driver's LLM cache and call log (its SQLite file), on the driver's
  node, so a bench has one cache and one log whatever the executor and no two processes on
  two nodes ever write one SQLite file.
- ``LimiterActor`` holds the one ``qplan.llm.rate_limits.Ledger`` of the bench, when limits are set.

Classical and bfs runs ask Ray for a whole CPU; LLM runs mostly wait on a provider and ask for
a quarter, their calls being bounded by ``--concurrency``/``--rpm``/``--tpm`` instead.
"""

from __future__ import annotations

import json
import logging
import os
import queue
import signal
import sys
import threading
import time
from dataclasses import dataclass, field

from qplan.core.errors import MissingDependencyError, UsageError
from qplan.llm.rate_limits import Ledger, Limits

LLM_RUN_CPUS = 0.25


NO_RAY = "--executor ray needs Ray: pip install 'qplan[ray]' (make install does)"


def import_ray():
    try:
        import ray
    except ImportError:
        raise MissingDependencyError(NO_RAY) from None
    return ray


def require_ray() -> None:
    """Refuse a missing Ray without importing it: the bench process itself never uses Ray, and
    importing it there costs every bench a second or more."""
    import importlib.util

    if importlib.util.find_spec("ray") is None:
        raise MissingDependencyError(NO_RAY)


# -- actors (classes made remote by the session; workers import this module to run them) --------


class StoreActor:
    def __init__(self, path: str):
        from qplan.llm.store import Store

        self.store = Store(path)

    def path(self) -> str:
        return str(self.store.path)

    def get(self, key: str):
        hit = self.store.get(key)
        return None if hit is None else (hit.text, hit.prompt_tokens, hit.completion_tokens, hit.cost_usd)

    def put(self, key: str, model: str, reply: tuple) -> None:
        from qplan.llm.store import CachedReply

        self.store.put(key, model, CachedReply(*reply))

    def log_call(self, fields: dict) -> None:
        self.store.log_call(**fields)

    def where(self) -> tuple[str, str]:
        import socket

        return socket.gethostname(), str(self.store.path)


class LimiterActor:
    def __init__(self, limits: Limits):
        self.ledger = Ledger(limits)

    def try_acquire(self, provider: str, tokens: int):
        return self.ledger.try_acquire(provider, tokens, time.monotonic())

    def release(self, ticket: int, tokens_used: int | None) -> None:
        self.ledger.release(ticket, tokens_used, time.monotonic())

    def backoff(self, provider: str, seconds: float) -> None:
        self.ledger.backoff(provider, seconds, time.monotonic())

    def snapshot(self) -> dict:
        return self.ledger.snapshot(time.monotonic())


# -- what a worker uses in place of the local store and limiter ------------------------------


class RemoteStore:
    """The three store calls LLMClient makes, forwarded to the StoreActor."""

    def __init__(self, actor):
        self.actor = actor
        self._path: str | None = None

    @property
    def path(self) -> str:
        """The driver's SQLite file the actor owns (traces record it for ``replay --rerun``)."""
        import ray

        if self._path is None:
            self._path = ray.get(self.actor.path.remote())
        return self._path

    def get(self, key: str):
        import ray

        from qplan.llm.store import CachedReply

        row = ray.get(self.actor.get.remote(key))
        return None if row is None else CachedReply(*row)

    def put(self, key: str, model: str, reply) -> None:
        import ray

        ray.get(self.actor.put.remote(key, model, (reply.text, reply.prompt_tokens, reply.completion_tokens,
                                                   reply.cost_usd)))

    def log_call(self, **fields) -> None:
        import ray

        # Waited for, so a run's calls are in the log before its result reaches the driver.
        ray.get(self.actor.log_call.remote(fields))


class RemoteLimiter:
    def __init__(self, actor, limits: Limits):
        self.actor = actor
        self.limits = limits

    def try_acquire(self, provider: str, tokens: int):
        import ray

        return ray.get(self.actor.try_acquire.remote(provider, tokens))

    def release(self, ticket: int, tokens_used: int | None) -> None:
        import ray

        ray.get(self.actor.release.remote(ticket, tokens_used))

    def backoff(self, provider: str, seconds: float) -> None:
        import ray

        ray.get(self.actor.backoff.remote(provider, seconds))


def run_task(job: dict, domain_text: str | None, store_actor, limiter_actor, limits: Limits) -> dict:
    """The Ray task: one job, on whichever worker Ray picked."""
    from qplan.bench.job import Job, run_job
    from qplan.llm.rate_limits import installed

    job = {**job, "problem": {**job["problem"], "domain_text": domain_text}}
    store = RemoteStore(store_actor) if store_actor is not None else None
    limiter = RemoteLimiter(limiter_actor, limits) if limiter_actor is not None else None
    with installed(limiter):
        return run_job(Job.from_json(job), store)


# -- the session ---------------------------------------------------------------------------------


@dataclass
class Settings:
    """What a session needs to start: plain data, so it can cross a pipe."""

    address: str | None = None
    runtime_env: dict | None = None
    jobs: int = 0
    retries: int = 3
    limits: dict = field(default_factory=dict)
    needs_store: bool = False
    store_path: str | None = None


def forwarded_env(runtime_env: dict) -> dict:
    """qplan's own settings (QPLAN_*) follow the bench to its workers; QPLAN_HOME does not:
    the cache lives with the driver, and a worker's home is its node's business."""
    env = {k: v for k, v in os.environ.items() if k.startswith("QPLAN_") and k != "QPLAN_HOME"}
    env.update(runtime_env.get("env_vars") or {})
    return env


class RaySession:
    def __init__(self, settings: Settings):
        self.settings = settings
        self.capacity = 0
        self._ray = None
        self._connected_here = False
        self._actors: list = []
        self._in_flight: dict = {}  # ObjectRef -> job id
        self._domains: dict[str, object] = {}

    def start(self) -> int:
        """Connect (unless this process is connected already), make the actors; the capacity."""
        ray = self._ray = import_ray()
        s = self.settings
        if not ray.is_initialized():
            env = dict(s.runtime_env or {})
            env_vars = forwarded_env(env)
            if env_vars:
                env["env_vars"] = env_vars
            kwargs: dict = {"runtime_env": env or None, "log_to_driver": False, "logging_level": logging.ERROR}
            if s.address:
                kwargs["address"] = s.address
            else:
                kwargs.update(include_dashboard=False)
            try:
                ray.init(**kwargs)
            except (ConnectionError, ValueError, RuntimeError) as exc:
                where = f"the Ray cluster at {s.address}" if s.address else "a local Ray instance"
                raise UsageError(f"cannot connect to {where}: {' '.join(str(exc).split())[:300]}") from None
            self._connected_here = True
        limits = Limits(**s.limits)
        self._store = self._store_actor(ray) if s.needs_store else None
        self._limiter = None
        if limits.active and self._store is not None:
            self._limiter = ray.remote(LimiterActor).options(num_cpus=0).remote(limits)
            self._actors.append(self._limiter)
        self._limits = limits
        self._task = ray.remote(run_task)
        cpus = int(ray.cluster_resources().get("CPU", 1))
        self.capacity = s.jobs if s.jobs else max(2, 2 * cpus)
        return self.capacity

    def _store_actor(self, ray):
        from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

        # The file is the driver's: the actor opens it on the driver's node. A Ray Client driver
        # (ray://) has no node of its own; Ray then names the head node, where the cache will live.
        node = ray.get_runtime_context().get_node_id()
        options = {"num_cpus": 0, "max_restarts": 0,
                   "scheduling_strategy": NodeAffinitySchedulingStrategy(node, soft=False)}
        actor = ray.remote(StoreActor).options(**options).remote(self.settings.store_path)
        ray.get(actor.where.remote())  # fail now, not in the middle of a run
        self._actors.append(actor)
        return actor

    def submit(self, job_id: int, job: dict) -> None:
        ray = self._ray
        problem = job["problem"]
        text = problem.get("domain_text")
        ref = None
        if text is not None:
            ref = self._domains.get(text)
            if ref is None:  # each domain's text goes into the object store once
                ref = self._domains[text] = ray.put(text)
        job = {**job, "problem": {**problem, "domain_text": None}}
        threaded = bool(job.get("threaded"))
        future = self._task.options(num_cpus=LLM_RUN_CPUS if threaded else 1, max_retries=self.settings.retries,
                                    retry_exceptions=False, name="qplan-run").remote(
            job, ref, self._store, self._limiter, self._limits)
        self._in_flight[future] = job_id

    def wait(self, timeout: float) -> list[tuple[int, dict | None, str | None]]:
        """Finished jobs as (id, payload, None), or (id, None, why) for a run Ray could not bring back."""
        ray = self._ray
        if not self._in_flight:
            time.sleep(min(timeout, 0.05))
            return []
        ready, rest = ray.wait(list(self._in_flight), num_returns=1, timeout=timeout)
        if not ready:
            return []
        if rest:
            more, _ = ray.wait(rest, num_returns=len(rest), timeout=0)
            ready += more
        out = []
        for ref in ready:
            job_id = self._in_flight.pop(ref)
            try:
                out.append((job_id, ray.get(ref), None))
            except ray.exceptions.RayError as exc:
                out.append((job_id, None, f"{type(exc).__name__}: {' '.join(str(exc).split())[:1500]}"))
        return out

    def close(self) -> None:
        """End the session. Tasks in flight are not cancelled one by one (see the module's
        docstring): a session that connected here disconnects, which ends them with its job."""
        ray = self._ray
        if ray is None:
            return
        if self._connected_here:
            ray.shutdown()
        else:  # a caller's connection: leave it as it was, but take this bench's actors away
            for actor in self._actors:
                try:
                    ray.kill(actor)
                except Exception:  # noqa: BLE001 -- an actor already gone is what we want
                    pass
        self._ray = None


# -- the session in a process of its own -----------------------------------------------------------
# Commands come as JSON lines on stdin: {"op": "start", ...Settings}, then {"op": "submit", "id":
# N, "job": {...}}; end of input ends the session. Events go out as JSON lines on the file
# descriptor named by the first argument: {"ready": capacity}, {"error": message} (start failed),
# {"done": id, "payload": ...}, {"lost": id, "error": ...}, {"fatal": message} (the session broke).


def _emit(out, lock: threading.Lock, event: dict) -> None:
    with lock:
        out.write(json.dumps(event) + "\n")
        out.flush()


def main(argv: list[str]) -> int:
    out = os.fdopen(int(argv[0]), "w", encoding="utf-8")
    lock = threading.Lock()
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the bench process decides; it ends us by SIGTERM

    def on_term(_signum, _frame):
        raise SystemExit(0)

    signal.signal(signal.SIGTERM, on_term)
    commands: queue.Queue = queue.Queue()

    def read() -> None:
        for line in sys.stdin:
            if line.strip():
                commands.put(json.loads(line))
        commands.put(None)

    threading.Thread(target=read, daemon=True).start()
    first = commands.get()
    if first is None:
        return 0
    settings = Settings(**{k: v for k, v in first.items() if k != "op"})
    session = RaySession(settings)
    try:
        try:
            capacity = session.start()
        except Exception as exc:  # noqa: BLE001 -- told to the bench in one line, whatever it was
            _emit(out, lock, {"error": " ".join(str(exc).split())[:500] or type(exc).__name__})
            return 2
        _emit(out, lock, {"ready": capacity})
        while True:
            try:
                while (command := commands.get_nowait()) is not None:
                    session.submit(command["id"], command["job"])
                break  # end of input: whatever is still in flight is discarded with the session
            except queue.Empty:
                pass
            try:
                finished = session.wait(0.2)
            except Exception as exc:  # noqa: BLE001 -- the cluster broke under the session
                _emit(out, lock, {"fatal": f"{type(exc).__name__}: {' '.join(str(exc).split())[:500]}"})
                return 3
            for job_id, payload, error in finished:
                if error is None:
                    _emit(out, lock, {"done": job_id, "payload": payload, "received": time.time()})
                else:
                    _emit(out, lock, {"lost": job_id, "error": error})
        return 0
    finally:
        session.close()


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
