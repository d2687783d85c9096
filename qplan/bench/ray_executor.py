"""A bench's runs as Ray tasks: on a cluster (``--ray-address``) or a Ray started for it.

The driver submits at most ``--jobs`` runs at a time (by default twice the cluster's CPUs, so
no CPU waits for the driver) and records each as it comes back; see qplan.bench.executors.
Classical and bfs runs ask Ray for a whole CPU; LLM runs mostly wait on a provider and ask
for a quarter, their calls being bounded by ``--concurrency``/``--rpm``/``--tpm`` instead.

Two actors serve the workers, both owned by the driver and gone with it:

- ``StoreActor`` owns the driver's LLM cache and call log (its SQLite file), on the driver's
  node. Every worker reads and writes through it, so a bench has one cache and one log
  whatever the executor, ``--cache only`` behaves as locally, and no two processes on two
  nodes ever write one SQLite file (SQLite's locking is not safe over network filesystems).
  One actor serialises the writes; a round trip costs about a millisecond, nothing next to
  a model call.
- ``LimiterActor`` holds the one ``qplan.llm.rate_limits.Ledger`` of the bench, when limits are set.

A worker that dies mid-run (killed, out of memory, its node lost) is retried by Ray up to
``--retries`` times; a run that still fails is an infrastructure error (executors.record_infra_error).
Ray is imported only here, and only when ``--executor ray`` is chosen.
"""

from __future__ import annotations

import logging
import os
import time
from collections import deque
from contextlib import contextmanager

from qplan.bench import executors
from qplan.core.errors import MissingDependencyError, UsageError
from qplan.llm.rate_limits import Ledger, Limits

LLM_RUN_CPUS = 0.25
WAIT_S = 0.5  # the driver wakes at least this often, so Ctrl-C and --max-cost act promptly


def import_ray():
    try:
        import ray
    except ImportError:
        raise MissingDependencyError("--executor ray needs Ray: pip install 'qplan[ray]' (make install does)") from None
    return ray


# -- actors (classes made remote on the driver; workers import this module to run them) ----------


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


def run_task(spec, shipped, domain_text, shared, store_actor, limiter_actor, limits):
    """The Ray task: one run, on whichever worker Ray picked."""
    from qplan.llm.rate_limits import installed

    store = RemoteStore(store_actor) if store_actor is not None else None
    limiter = RemoteLimiter(limiter_actor, limits) if limiter_actor is not None else None
    with installed(limiter):
        return executors.run_shipped(spec, shipped, domain_text, shared, store)


# -- the driver ----------------------------------------------------------------------------------


def _forwarded_env(runtime_env: dict) -> dict:
    """qplan's own settings (QPLAN_*) follow the bench to its workers; QPLAN_HOME does not:
    the cache lives with the driver, and a worker's home is its node's business."""
    env = {k: v for k, v in os.environ.items() if k.startswith("QPLAN_") and k != "QPLAN_HOME"}
    env.update(runtime_env.get("env_vars") or {})
    return env


def check_reachable(address: str, timeout_s: float = 5.0) -> None:
    """Refuse at once an address where nothing listens: Ray itself would wait for it forever."""
    import socket

    if address == "auto" or "://" in address and not address.startswith("ray://"):
        return
    host, _, port = address.removeprefix("ray://").rpartition(":")
    if not host or not port.isdigit():
        raise UsageError(f"--ray-address {address!r} is not auto, HOST:PORT or ray://HOST:PORT")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=timeout_s).close()
    except OSError as exc:
        raise UsageError(f"no Ray cluster answers at {address} ({exc.strerror or exc}); start one with "
                         "'ray start --head' or fix --ray-address") from None


@contextmanager
def connected(address: str | None, runtime_env: dict | None):
    """Connected to the cluster at ``address`` (or a Ray started here) for the bench."""
    ray = import_ray()
    if ray.is_initialized():  # the caller connected already (qplan used as a library)
        yield ray
        return
    env = dict(runtime_env or {})
    env_vars = _forwarded_env(env)
    if env_vars:
        env["env_vars"] = env_vars
    kwargs: dict = {"runtime_env": env or None, "log_to_driver": False, "logging_level": logging.ERROR}
    if address:
        check_reachable(address)
        kwargs["address"] = address
    else:
        kwargs.update(include_dashboard=False)
    try:
        ray.init(**kwargs)
    except (ConnectionError, ValueError, RuntimeError) as exc:
        where = f"the Ray cluster at {address}" if address else "a local Ray instance"
        raise UsageError(f"cannot connect to {where}: {' '.join(str(exc).split())[:300]}") from None
    try:
        yield ray
    finally:
        ray.shutdown()


def _store_actor(ray):
    from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

    from qplan.llm.paths import store_path

    options: dict = {"num_cpus": 0, "max_restarts": 0}
    # The file is the driver's: the actor opens it on the driver's node. A Ray Client driver
    # (ray://) has no node of its own; Ray then names the head node, where the cache will live.
    node = ray.get_runtime_context().get_node_id()
    options["scheduling_strategy"] = NodeAffinitySchedulingStrategy(node, soft=False)
    actor = ray.remote(StoreActor).options(**options).remote(str(store_path().resolve()))
    ray.get(actor.where.remote())  # fail now, not in the middle of a run
    return actor


class _Shipper:
    """Problem text per run; each domain's text put in Ray's object store once."""

    def __init__(self, ray):
        self.ray = ray
        self.domains: dict[str, object] = {}

    def __call__(self, spec):
        shipped, domain_text = executors.ship(spec)
        if domain_text is None:
            return shipped, None
        ref = self.domains.get(spec.domain_path)
        if ref is None:
            ref = self.domains[spec.domain_path] = self.ray.put(domain_text)
        return shipped, ref


def run_on_ray(bench, todo, tally, outcome, on_result) -> None:
    config = bench.config
    with connected(config.ray_address, config.ray_runtime_env) as ray:
        shared = {**bench.shared_config(), "api_key": bench.config.api_key}
        store = _store_actor(ray) if any(spec.threaded for spec in todo) else None
        limits = executors.limits_of(config)
        limiter = ray.remote(LimiterActor).options(num_cpus=0).remote(limits) if limits.active and store else None
        task = ray.remote(run_task)
        cpus = int(ray.cluster_resources().get("CPU", 1))
        cap = config.jobs if config.jobs else max(2, 2 * cpus)
        ship = _Shipper(ray)
        pending = deque(todo)
        in_flight: dict = {}
        try:
            while pending or in_flight:
                while pending and len(in_flight) < cap and not bench._stop.is_set():
                    if bench._over_budget(tally, len(in_flight)):
                        outcome.stopped_for_cost = True
                        bench._stop.set()
                        break
                    spec = pending.popleft()
                    shipped, domain = ship(spec)
                    ref = task.options(num_cpus=LLM_RUN_CPUS if spec.threaded else 1, max_retries=config.retries,
                                       retry_exceptions=False, name="qplan-run").remote(
                        spec, shipped, domain, shared, store, limiter, limits)
                    in_flight[ref] = (spec, time.time())
                if not in_flight:
                    break
                ready, _ = ray.wait(list(in_flight), num_returns=1, timeout=WAIT_S)
                for ref in ready:
                    spec, submitted = in_flight.pop(ref)
                    try:
                        payload = ray.get(ref)
                    except ray.exceptions.RayError as exc:
                        executors.record_infra_error(bench, spec, f"{type(exc).__name__}: {exc}", config.retries + 1)
                        outcome.infra_errors += 1
                        continue
                    outcome.timings.append({"submitted": submitted, "received": time.time(), "started": payload["started"],
                                    "ended": payload["ended"], "pid": payload["pid"], "host": payload["host"]})
                    executors.finish(bench, spec, payload, tally, on_result)
        except KeyboardInterrupt:
            bench._stop.set()
            for ref in in_flight:  # runs in flight are discarded, as locally
                ray.cancel(ref, force=True)
            raise
