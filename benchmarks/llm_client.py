"""Client overhead per call without a model (fake model), cache hit latency, and throughput
of concurrent calls with simulated latency under a concurrency limit of 8.

    python benchmarks/llm_client.py
"""

from __future__ import annotations

import os
import statistics
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor

os.environ["QPLAN_HOME"] = tempfile.mkdtemp(prefix="qplan-bench-")

from qplan.llm import client as client_module  # noqa: E402
from qplan.llm.client import LLMClient, LLMSettings  # noqa: E402
from qplan.llm.fake import scripted  # noqa: E402

CALLS = 300


def per_call_ms(cache: str) -> float:
    model = scripted(f"overhead-{cache}")
    model.default = "Action: pick-up(a)"
    client = LLMClient(LLMSettings(cache=cache))
    client.complete([{"role": "user", "content": "warm up"}], model=f"fake/{model.name}")
    times = []
    for i in range(CALLS):
        started = time.perf_counter()
        client.complete([{"role": "user", "content": f"state {i}"}], model=f"fake/{model.name}", temperature=0.0)
        times.append(time.perf_counter() - started)
    return statistics.median(times) * 1000


def hit_ms() -> float:
    model = scripted("hits")
    model.default = "Action: stack(a,b)"
    client = LLMClient()
    messages = [{"role": "user", "content": "the same request"}]
    client.complete(messages, "fake/hits", temperature=0.0)
    times = []
    for _ in range(CALLS):
        started = time.perf_counter()
        assert client.complete(messages, "fake/hits", temperature=0.0).cached
        times.append(time.perf_counter() - started)
    return statistics.median(times) * 1000


def throughput(calls: int = 48, latency_s: float = 0.5, limit: int = 8) -> tuple[float, float]:
    client_module.set_concurrency(limit)
    model = scripted("slow")
    model.default, model.latency_s = "ok", latency_s
    client = LLMClient(LLMSettings(cache="off"))
    started = time.perf_counter()
    with ThreadPoolExecutor(max_workers=32) as pool:
        list(pool.map(lambda i: client.complete([{"role": "user", "content": str(i)}], "fake/slow"), range(calls)))
    elapsed = time.perf_counter() - started
    return calls / elapsed, elapsed


def main() -> None:
    print(f"client overhead per call, cache off: {per_call_ms('off'):.2f} ms (median of {CALLS}; goal < 5 ms)")
    print(f"client overhead per call, cache on (miss + write): {per_call_ms('on'):.2f} ms")
    print(f"cache hit latency: {hit_ms():.2f} ms")
    rate, elapsed = throughput()
    print(f"48 calls of 0.5 s under a limit of 8: {elapsed:.2f} s, {rate:.1f} calls/s (ideal 3.0 s, 16 calls/s)")


if __name__ == "__main__":
    main()
