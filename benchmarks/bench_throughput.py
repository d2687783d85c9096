"""Bench throughput with the scripted model and simulated latency, at --jobs 1, 4 and 16.

    python benchmarks/bench_throughput.py
"""

from __future__ import annotations

import os
import shutil
import tempfile
import time
from pathlib import Path

os.environ["QPLAN_HOME"] = tempfile.mkdtemp(prefix="qplan-bench-")

from common import ROOT  # noqa: E402

from qplan.bench.driver import Bench  # noqa: E402
from qplan.bench.plan import BenchConfig  # noqa: E402
from qplan.llm import client  # noqa: E402
from qplan.llm.fake import scripted  # noqa: E402

LATENCY = 0.25
PROBLEMS = 32


def reply(messages):
    return "Action Sequence: pick-up(a), stack(a,b)"


def main() -> None:
    work = Path(tempfile.mkdtemp(prefix="qplan-throughput-"))
    folder = work / "blocksworld"
    folder.mkdir()
    shutil.copyfile(ROOT / "domains/blocksworld/domain.pddl", folder / "domain.pddl")
    for i in range(1, PROBLEMS + 1):
        shutil.copyfile(ROOT / f"domains/blocksworld/problems/p{i:03d}.pddl", folder / f"p{i:03d}.pddl")
    model = scripted("throughput")
    model.default, model.latency_s = reply, LATENCY
    client.set_concurrency(16)
    client.import_litellm()  # a one-off import cost, kept out of the timings
    print(f"{PROBLEMS} I/O runs, one model call of {LATENCY} s each (scripted model)")
    for jobs in (1, 4, 16):
        config = BenchConfig(problems=[str(folder)], planners=["io"], out=work / f"j{jobs}", model="fake/throughput",
                             jobs=jobs, cache="off")
        started = time.perf_counter()
        outcome = Bench(config).run()
        elapsed = time.perf_counter() - started
        print(f"--jobs {jobs:>2}: {outcome.tally.done} runs in {elapsed:5.2f} s = {outcome.tally.done / elapsed:5.1f} runs/s "
              f"(latency-bound ideal {min(jobs, PROBLEMS) / LATENCY:.1f})")
    shutil.rmtree(work)


if __name__ == "__main__":
    main()
