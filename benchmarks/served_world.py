"""A world model over HTTP (`qplan serve-world`) against the same world in-process, on loopback.

1. Throughput: breadth-first search (every transition it tries is a world-model query) on the
   same problems, in-process and served; queries per second both ways, and the time HTTP adds
   to each query (from the per-query latencies every trace records).
2. A world where each query costs 50 ms (the server sleeps in every step, standing for a
   simulator): Boomerang (a scripted model proposing the shortest plan) against breadth-first
   search. world_s is most of the wall time, so Boomerang's lower WMQ is lower wall time.

    python benchmarks/served_world.py [--smoke]
"""

from __future__ import annotations

import os
import statistics
import sys
import time
from pathlib import Path

from common import ROOT, options, record, size

sys.path.insert(0, str(ROOT))  # the serve-world helper is the tests' own
from qplan.api import solve_with_trace  # noqa: E402
from tests.served_helpers import TOKEN, serving  # noqa: E402

os.environ["QPLAN_WORLD_TOKEN"] = TOKEN  # the server and this client share it

DOMAIN = ROOT / "domains" / "blocksworld"
COST_S = 0.05


def latencies(trace) -> list[float]:
    return [e.latency_s for e in trace.queries() if e.latency_s is not None]


def throughput(problems: list[Path]) -> None:
    print(f"{'problem':<16} {'WMQ':>6} {'in-process q/s':>15} {'served q/s':>11} {'added ms/query':>15} "
          f"{'served p50 ms':>14} {'p95 ms':>7}")
    total_local = total_served = total_wmq = 0.0
    for problem in problems:
        local, local_trace = solve_with_trace(problem, "bfs", budget=None)
        with serving(problem) as served:
            remote, remote_trace = solve_with_trace(served.url, "bfs", budget=None)
        assert (remote.plan, remote.wmq) == (local.plan, local.wmq), "the served world must answer the same"
        lat = sorted(latencies(remote_trace))
        added = (remote.world_s - local.world_s) / remote.wmq * 1000
        total_local += local.wall_s
        total_served += remote.wall_s
        total_wmq += remote.wmq
        print(f"{problem.name:<16} {remote.wmq:>6} {local.wmq / local.wall_s:>15.0f} {remote.wmq / remote.wall_s:>11.0f} "
              f"{added:>15.2f} {statistics.median(lat) * 1000:>14.2f} {lat[int(0.95 * (len(lat) - 1))] * 1000:>7.2f}")
    print(f"{'all':<16} {int(total_wmq):>6} {total_wmq / total_local:>15.0f} {total_wmq / total_served:>11.0f} "
          f"{(total_served - total_local) / total_wmq * 1000:>15.2f}")
    record("served world queries per second", total_wmq / total_served, "/s", "the same world in-process",
           baseline=total_wmq / total_local)
    record("served world added latency per query", (total_served - total_local) / total_wmq * 1000, "ms",
           note="loopback HTTP, bfs")


def costly_world(problem: Path) -> None:
    from qplan.llm.fake import scripted

    shortest, _ = solve_with_trace(problem, "bfs", budget=None)
    scripted("served-bench").default = "Action Sequence: " + ", ".join(shortest.plan)
    # Once in-process first: the model client's first use imports litellm (seconds), not a query cost.
    solve_with_trace(problem, "boomerang", budget=None, model="fake/served-bench", cache="off")
    print(f"\neach query costs {COST_S * 1000:.0f} ms (served world sleeping in every step), {problem.name}:")
    print(f"{'planner':<10} {'WMQ':>5} {'wall s':>8} {'world_s':>8} {'llm_s':>7} {'world share':>12}")
    rows = {}
    with serving(problem, "--delay", str(COST_S)) as served:
        for planner, model in (("bfs", None), ("boomerang", "fake/served-bench")):
            result, _ = solve_with_trace(served.url, planner, budget=None, model=model, cache="off")
            assert result.success, result.error
            rows[planner] = result
            print(f"{planner:<10} {result.wmq:>5} {result.wall_s:>8.2f} {result.world_s:>8.2f} {result.llm_s:>7.3f} "
                  f"{result.world_s / result.wall_s:>12.1%}")
    bfs, boomerang = rows["bfs"], rows["boomerang"]
    print(f"Boomerang: {bfs.wmq / boomerang.wmq:.1f}x fewer WMQ, {bfs.wall_s / boomerang.wall_s:.1f}x less wall time")
    record("Boomerang wall time, 50 ms queries", boomerang.wall_s, "s", "bfs on the same served world",
           baseline=bfs.wall_s, note=f"WMQ {boomerang.wmq} vs {bfs.wmq}")
    record("bfs world_s share, 50 ms queries", bfs.world_s / bfs.wall_s, "share")


def main() -> None:
    options(__doc__)
    names = size(["p001.pddl", "p002.pddl", "p005.pddl", "p010.pddl"], ["p001.pddl"])
    started = time.perf_counter()
    throughput([DOMAIN / "problems" / n for n in names])
    costly_world(DOMAIN / "problems" / size("p002.pddl", "p001.pddl"))
    print(f"\n(done in {time.perf_counter() - started:.0f} s)")


if __name__ == "__main__":
    main()
