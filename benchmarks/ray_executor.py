"""`qplan bench --executor local --jobs 2` against `--executor ray` on a local 2-CPU Ray cluster.

The same bench both ways: PlanBench's 600 Blocksworld problems with classical:gbfs-lmcut.
Prints both wall times and their ratio (the goal: Ray within 1.3x of local on one machine),
and Ray's scheduling overhead per task, from the time stamps each run brings back: on each
worker process, the gap between a run ending (with another waiting) and the next starting,
plus the time from a run's end to its result reaching the driver.

The cluster (`ray start --head --block` on 127.0.0.1, 2 CPUs, no dashboard) is started here
and stopped at the end, unless ``--ray-address`` names a running one; starting it is not
counted, connecting to it is.

    python benchmarks/ray_executor.py [--limit N] [--ray-address HOST:PORT] [--smoke]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import tempfile
from pathlib import Path

from common import (
    infra_errors,
    options,
    planbench_blocksworld,
    ray_address_option,
    ray_cluster,
    record,
    run_bench,
    run_timings,
    runs_done,
    size,
)

PLANNER = "classical:gbfs-lmcut"
GOAL = 1.3


def bench(problems: list[Path], out: Path, **config):
    wall, outcome = run_bench(problems, [PLANNER], out, **config)
    assert runs_done(outcome) == len(problems) and not infra_errors(outcome), outcome
    return wall, outcome


def comparable(path: Path) -> list[str]:
    from qplan.bench.results import iter_results

    rows = []
    for r in iter_results(path):
        # Times (and run ids, unique per run) differ between any two runs of the same bench.
        d = r.model_dump(exclude={"wall_s", "world_s", "llm_s", "search_stats", "run_id"})
        rows.append(json.dumps(d, sort_keys=True))
    return sorted(rows)


def overheads(timings: list[dict]) -> tuple[float, float, float, float]:
    """Medians, in seconds: from a worker being free (and a run waiting) to the run starting;
    from a run's end to its result at the driver; the run itself; and the first start-up."""
    dispatch = []
    by_worker: dict[tuple, list[dict]] = {}
    for t in timings:
        by_worker.setdefault((t["host"], t["pid"]), []).append(t)
    for runs in by_worker.values():
        runs.sort(key=lambda t: t["started"])
        for before, after in zip(runs, runs[1:], strict=False):
            dispatch.append(after["started"] - max(before["ended"], after["submitted"]))
    back = [t["received"] - t["ended"] for t in timings]
    run = [t["ended"] - t["started"] for t in timings]
    startup = min(t["started"] for t in timings) - min(t["submitted"] for t in timings)
    # A bench too small for any worker to run twice has no dispatch gap to measure.
    return (statistics.median(dispatch) if dispatch else 0.0), statistics.median(back), statistics.median(run), startup


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--limit", type=int, default=None, help="only the first N problems")
    ray_address_option(parser)
    args = options(__doc__, parser)
    # --smoke: four runs, two on each of the two workers, so a dispatch gap is still measured
    problems = planbench_blocksworld()[: size(args.limit, 4)]
    work = Path(tempfile.mkdtemp(prefix="qplan-ray-bench-"))
    os.environ["QPLAN_HOME"] = str(work / "home")
    try:
        local_wall, _ = bench(problems, work / "local", executor="local", jobs=2)
        print(f"local --jobs 2: {len(problems)} runs of {PLANNER} in {local_wall:.1f} s", flush=True)
        with ray_cluster(cpus=2, address=args.ray_address) as address:
            ray_wall, outcome = bench(problems, work / "ray", executor="ray", ray_address=address, jobs=0)
        same = comparable(work / "local" / "results.jsonl") == comparable(work / "ray" / "results.jsonl")
        dispatch, back, run, startup = overheads(run_timings(outcome))
        ratio = ray_wall / local_wall
        print(f"ray (local 2-CPU cluster): {ray_wall:.1f} s; ratio ray/local {ratio:.2f} "
              f"({'within' if ratio <= GOAL else 'over'} the {GOAL}x goal); same results: {'yes' if same else 'NO'}")
        print(f"scheduling overhead per task (medians): {(dispatch + back) * 1000:.1f} ms = "
              f"{dispatch * 1000:.1f} ms from a free worker to the next run starting + {back * 1000:.1f} ms from "
              f"a run's end to its result at the driver; a run itself takes {run * 1000:.0f} ms on the worker; "
              f"the first run started {startup:.1f} s after the first submission (worker start-up)")
        what = f"{len(problems)} PlanBench Blocksworld runs of {PLANNER}, 2 CPUs"
        record("ray.classical.wall", ray_wall, "s", compared_with="--executor local --jobs 2", baseline=local_wall,
               note=f"{what}; same results: {'yes' if same else 'NO'}")
        record("ray.classical.scheduling_per_task", (dispatch + back) * 1000, "ms",
               compared_with="a run on the worker", baseline=run * 1000,
               note=f"{dispatch * 1000:.1f} ms dispatch + {back * 1000:.1f} ms back, medians")
        record("ray.classical.first_run_startup", startup, "s", note="first submission to first run start")
        assert same, "Ray gave other results than the local executor"
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
