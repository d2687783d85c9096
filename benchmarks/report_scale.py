"""Report time and memory on 50,000 results, and memory while streaming results.jsonl.

    python benchmarks/report_scale.py [--smoke]
"""

from __future__ import annotations

import random
import tempfile
import time
import tracemalloc
from pathlib import Path

from common import options, record, size

from qplan.bench.report.metrics import table
from qplan.bench.report.tables import markdown
from qplan.bench.results import iter_results, load_results
from qplan.core.records import RunResult


def synthetic(rng: random.Random, index: int) -> RunResult:
    planner = rng.choice(["boomerang", "toi-dfs", "react", "classical"])
    success = rng.random() < 0.6
    wmq = rng.randint(1, 20) if success else rng.randint(10, 40)
    return RunResult(problem=f"bw/p{index % 600:03d}.pddl", domain=rng.choice(["blocksworld", "logistics"]),
                     planner=planner, model=None if planner == "classical" else "openai/gpt-4o", success=success,
                     status="solved" if success else "step_limit", plan=["pick-up(a)"] * rng.randint(2, 12),
                     wmq=wmq, plan_length=rng.randint(2, 12), optimal_length=rng.randint(2, 12),
                     llm_calls=rng.randint(0, 30), prompt_tokens=rng.randint(0, 50_000),
                     completion_tokens=rng.randint(0, 5_000), cost_usd=rng.random() / 10, seed=index % 3)


def main() -> None:
    options(__doc__)
    count = size(50_000, 500)
    rng = random.Random(0)
    folder = Path(tempfile.mkdtemp(prefix="qplan-report-"))
    path = folder / "results.jsonl"
    with path.open("w") as handle:
        for index in range(count):
            handle.write(synthetic(rng, index).model_dump_json() + "\n")
    size_mb = path.stat().st_size / 1e6

    tracemalloc.start()
    streamed = sum(1 for _ in iter_results(path))
    _, stream_peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()

    tracemalloc.start()
    started = time.perf_counter()
    results = load_results([folder])
    rows = table(results)
    text = markdown(rows)
    elapsed = time.perf_counter() - started
    _, loaded_peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert text and streamed == count
    what = f"{count} results, {size_mb:.1f} MB"
    record("report.time", elapsed, "s", note=f"read all + table + markdown; {what}")
    record("report.peak_memory", loaded_peak / 1e6, "MB", compared_with="results file size", baseline=size_mb,
           note=f"tracemalloc peak; {what}")
    record("report.streaming_read_peak", stream_peak / 1e6, "MB", compared_with="results file size",
           baseline=size_mb, note=what)


if __name__ == "__main__":
    main()
