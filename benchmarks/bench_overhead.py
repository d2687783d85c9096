"""What the bench itself costs per run, and its throughput when the model takes its time.

Overhead: I/O runs whose scripted model answers at once, so a run's wall time is the bench's own
work (planning the runs, the run, its trace and result row), with the local executor and with
Ray on a throwaway local 2-CPU cluster, both at two runs at a time. Throughput: the same runs
with each model call taking 0.25 s, at --jobs 1, 4 and 16, against the latency-bound ideal.

    python benchmarks/bench_overhead.py [--executor local|ray] [--ray-address HOST:PORT] [--smoke]

``--executor ray`` measures both (the local figure is Ray's baseline); ``local`` only the local one.
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
from pathlib import Path

from common import (
    ROOT,
    SCRIPTED,
    SCRIPTED_RUNTIME_ENV,
    fresh_home,
    infra_errors,
    options,
    ray_address_option,
    ray_cluster,
    record,
    run_bench,
    runs_done,
    scripted_workers,
    size,
)

fresh_home()

from qplan.bench.results import iter_results  # noqa: E402
from qplan.llm import client  # noqa: E402
from qplan.llm.fake import scripted  # noqa: E402


def problems_folder(work: Path, count: int) -> Path:
    folder = work / "blocksworld"
    folder.mkdir(parents=True)
    shutil.copyfile(ROOT / "domains/blocksworld/domain.pddl", folder / "domain.pddl")
    for i in range(1, count + 1):
        shutil.copyfile(ROOT / f"domains/blocksworld/problems/p{i:03d}.pddl", folder / f"p{i:03d}.pddl")
    return folder


def per_run_ms(folder: Path, out: Path, seeds: int, **config) -> tuple[float, int]:
    wall, outcome = run_bench([folder], ["io"], out, model=f"fake/{SCRIPTED}", cache="off",
                              seeds=list(range(seeds)), **config)
    done = runs_done(outcome)
    assert done and not infra_errors(outcome), outcome
    unanswered = [r.error for r in iter_results(out / "results.jsonl") if r.llm_calls == 0 or "fake model" in (r.error or "")]
    assert not unanswered, f"runs the scripted model did not answer: {unanswered[:3]}"
    return wall / done * 1000, done


def throughput(folder: Path, work: Path, seeds: int) -> None:
    latency = size(0.25, 0.02)
    model = scripted(SCRIPTED)
    model.latency_s = latency
    client.set_concurrency(16)
    for jobs in size((1, 4, 16), (4,)):
        wall, outcome = run_bench([folder], ["io"], work / f"latency-j{jobs}", model=f"fake/{SCRIPTED}", jobs=jobs,
                                  cache="off", seeds=list(range(seeds)))
        done = runs_done(outcome)
        record(f"bench_throughput.jobs{jobs}", done / wall, "/s", compared_with="latency-bound ideal",
               baseline=min(jobs, done) / latency, note=f"{done} I/O runs, {latency} s per model call")
    model.latency_s = 0.0


def main() -> None:
    parser = argparse.ArgumentParser(description="the bench's own cost per run")
    parser.add_argument("--executor", choices=["local", "ray"], default="ray")
    ray_address_option(parser)
    args = options(__doc__, parser)
    problems, seeds = size(50, 4), size(4, 1)
    work = Path(tempfile.mkdtemp(prefix="qplan-overhead-"))
    try:
        folder = problems_folder(work, problems)
        scripted_workers()
        client.import_litellm()  # one-off costs (imports, first parse) are kept out of the timings:
        per_run_ms(problems_folder(work / "warm", 1), work / "warm-out", 1, jobs=1)
        one, done = per_run_ms(folder, work / "local1", seeds, jobs=1)
        record("bench_overhead.local_jobs1.per_run", one, "ms", note=f"{done} I/O runs, scripted model, no latency")
        two, done = per_run_ms(folder, work / "local2", seeds, jobs=2)
        record("bench_overhead.local_jobs2.per_run", two, "ms", compared_with="--jobs 1", baseline=one,
               note=f"{done} runs, wall time / runs")
        throughput(problems_folder(work / "latency", size(32, 4)), work, 1)
        if args.executor == "ray":
            with ray_cluster(cpus=2, address=args.ray_address) as address:
                ray, done = per_run_ms(folder, work / "ray", seeds, executor="ray", ray_address=address, jobs=2,
                                       ray_runtime_env=SCRIPTED_RUNTIME_ENV)
            record("bench_overhead.ray_jobs2.per_run", ray, "ms", compared_with="local --jobs 2", baseline=two,
                   note=f"{done} runs on a local 2-CPU Ray cluster, connecting included")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
