"""A throwaway Ray head node on 127.0.0.1, for the Ray tests and benchmarks/ray_executor.py.

``ray start --head --block`` in its own session, on free ports, with a fresh auth token (Ray
2.61 refuses a cluster without one); stopped, and its process group killed, when the ``with``
block ends.

It starts only what a one-node cluster of tests needs: no dashboard UI, no autoscaler monitor
(a fixed node never scales) and no log monitor (every driver here passes log_to_driver=False,
so nothing would read what it forwards). Ray has no switch for the rest: the dashboard process
(``ray start`` waits for it to register), the dashboard and runtime-env agents (the raylet
starts both) and, with ray[client] installed, the Ray Client server.
"""

from __future__ import annotations

import os
import secrets
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from tests.ports import free_ports

RAY = Path(sys.executable).parent / "ray"
# Workers start one at a time: by default a lease Ray cannot fill at once starts as many workers
# as the node has CPUs (measured: two for a lone task), and on 2 cores the one that never runs a
# task costs about 0.7 CPU-seconds per bench.
ONE_WORKER_AT_A_TIME = {"RAY_worker_maximum_startup_concurrency": "1"}


@dataclass
class Head:
    address: str  # HOST:PORT of the cluster's GCS
    token: str  # RAY_AUTH_TOKEN a driver needs to join it
    temp: Path  # a folder of the node's own, removed with it
    proc: subprocess.Popen | None = None
    stopping: bool = False

    def wait_up(self, timeout_s: float = 180) -> None:
        """Until ``ray start`` says the node runs; HeadFailed if it ends or never says so."""
        deadline = time.time() + timeout_s
        text = ""
        while "Ray runtime started" not in text:
            if self.proc.poll() is not None or time.time() > deadline:
                raise HeadFailed(f"ray start did not come up: {text[-2000:]}{self.node_logs()}")
            time.sleep(0.1)
            text = (self.temp / "ray-start.log").read_text()

    def node_logs(self) -> str:
        """The end of the raylet's and GCS's error logs: ``ray start`` only says it timed out."""
        logs = self.temp / "r" / "session_latest" / "logs"
        tails = []
        for name in ("raylet.err", "raylet.out", "gcs_server.err"):
            try:
                lines = (logs / name).read_text(errors="replace").splitlines()[-15:]
            except OSError:
                continue
            tails.append(f"\n--- {name} ---\n" + "\n".join(lines))
        return "".join(tails)

    def stop(self, wait: bool = True) -> None:
        """Stop this node (and only it), as ``ray stop`` on its machine would. ``wait=False``
        only starts the stop (the raylet goes first), leaving the rest to the ``with`` block's end."""
        if self.proc is None:
            return
        # --block makes `ray start` stop its node on SIGTERM; then the session's group is cleared.
        if not self.stopping:  # a second SIGTERM would cut short the stop the first one began
            self.stopping = True
            self.proc.send_signal(signal.SIGTERM)
        if not wait:
            return
        try:
            self.proc.wait(timeout=60)
        except subprocess.TimeoutExpired:
            pass
        try:
            os.killpg(self.proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


class HeadFailed(RuntimeError):
    """``ray start`` did not come up; the message holds the end of its log."""


@contextmanager
def head_node(cpus: int = 2, object_store_mb: int = 100, env: dict[str, str] | None = None,
              python: Path | None = None, wait: bool = True, ray_defaults: bool = False) -> Iterator[Head]:
    """``python``: the interpreter of another environment, whose workers then run in it.
    ``ray_defaults``: start workers as Ray does by default (for the benchmarks that time Ray, as a
    user's cluster has it); otherwise one at a time, see below.
    ``wait=False`` yields at once, so the caller can do other work while the node starts; it
    then calls ``Head.wait_up()`` before using it."""
    token = secrets.token_hex(32)
    temp = Path(tempfile.mkdtemp(prefix="qpr", dir="/tmp"))  # short: Ray's socket paths have a length limit
    gcs, client, agent, agent_grpc, env_agent, metrics, dashboard, node, objects = free_ports(9)
    log = (temp / "ray-start.log").open("w")
    ray = [str(python), "-m", "ray.scripts.scripts"] if python else [str(RAY)]
    proc = subprocess.Popen(
        [*ray, "start", "--head", "--block", "--node-ip-address", "127.0.0.1", "--port", str(gcs),
         "--num-cpus", str(cpus), "--num-gpus", "0", "--include-dashboard=false", "--disable-usage-stats",
         "--object-store-memory", str(object_store_mb * 1024 * 1024), "--temp-dir", str(temp / "r"),
         "--ray-client-server-port", str(client), "--dashboard-port", str(dashboard),
         "--dashboard-agent-listen-port", str(agent), "--dashboard-agent-grpc-port", str(agent_grpc),
         "--runtime-env-agent-port", str(env_agent), "--metrics-export-port", str(metrics),
         "--node-manager-port", str(node), "--object-manager-port", str(objects),
         "--no-monitor", "--include-log-monitor=false"],
        # No idle workers started for the first driver: they lack the runtime env every driver here
        # asks for, so its tasks would start workers of their own anyway.
        # Stopped at once, as `ray stop` stops a node: on SIGTERM `ray start --block` would first
        # drain the node for up to 30 s (for Ray Serve's proxies), with a bench's driver attached.
        env={**os.environ, **(env or {}), "RAY_AUTH_TOKEN": token, "RAY_USAGE_STATS_ENABLED": "0",
             "RAY_prestart_worker_first_driver": "false", "RAY_GRACEFUL_SHUTDOWN_DRAIN_TIMEOUT_S": "0",
             **({} if ray_defaults else ONE_WORKER_AT_A_TIME)},
        stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    head = Head(address=f"127.0.0.1:{gcs}", token=token, temp=temp, proc=proc)
    try:
        if wait:
            head.wait_up()
        yield head
    finally:
        head.stop()
        log.close()
        shutil.rmtree(temp, ignore_errors=True)
