"""Report time on 10,000 results, and memory while reading results.jsonl.

    python benchmarks/report_scale.py
"""

from __future__ import annotations

import random
import tempfile
import time
import tracemalloc
from pathlib import Path

from qplan.bench.report.metrics import table
from qplan.bench.report.tables import markdown
from qplan.bench.results import iter_results, load_results
from qplan.core.records import RunResult

COUNT = 10_000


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
    rng = random.Random(0)
    folder = Path(tempfile.mkdtemp(prefix="qplan-report-"))
    path = folder / "results.jsonl"
    with path.open("w") as handle:
        for index in range(COUNT):
            handle.write(synthetic(rng, index).model_dump_json() + "\n")
    size_mb = path.stat().st_size / 1e6

    tracemalloc.start()
    count = sum(1 for _ in iter_results(path))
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
    print(f"{count} results ({size_mb:.1f} MB): streaming read peak {stream_peak / 1e6:.2f} MB")
    print(f"report (read all + table + markdown, {len(rows)} rows): {elapsed:.2f} s, peak {loaded_peak / 1e6:.1f} MB")
    assert text


if __name__ == "__main__":
    main()
