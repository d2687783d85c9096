"""Client overhead per call without a model (fake model), cache hit latency, and throughput
of concurrent calls with simulated latency under a concurrency limit of 8.

    python benchmarks/llm_client.py [--smoke]
"""

from __future__ import annotations

import statistics
import time
from concurrent.futures import ThreadPoolExecutor

from common import fresh_home, options, record, size

fresh_home()  # before qplan.llm reads QPLAN_HOME

from qplan.llm import client as client_module  # noqa: E402
from qplan.llm.client import LLMClient, LLMSettings  # noqa: E402
from qplan.llm.fake import scripted  # noqa: E402

CALLS = 300  # replaced by the smoke size in main()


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
    global CALLS
    options(__doc__)
    CALLS = size(300, 20)
    goal = 5.0
    off = per_call_ms("off")
    record("llm_client.overhead_cache_off", off, "ms", compared_with="goal 5 ms", ratio=off / goal,
           note=f"median of {CALLS} calls, fake model")
    on = per_call_ms("on")
    record("llm_client.overhead_cache_on", on, "ms", compared_with="cache off", baseline=off,
           note="miss + write")
    record("llm_client.cache_hit", hit_ms(), "ms", note=f"median of {CALLS}")
    calls, latency, limit = size(48, 8), size(0.5, 0.05), 8
    rate, elapsed = throughput(calls, latency, limit)
    ideal = calls / min(calls, limit) * latency
    record("llm_client.concurrent_calls", rate, "/s", compared_with="latency-bound ideal",
           baseline=calls / ideal, note=f"{calls} calls of {latency} s under a limit of {limit}: {elapsed:.2f} s")


if __name__ == "__main__":
    main()
