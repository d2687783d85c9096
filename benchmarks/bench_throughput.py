"""Bench throughput with the scripted model and simulated latency, at --jobs 1, 4 and 16.

    python benchmarks/bench_throughput.py [--smoke]
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

from common import ROOT, SCRIPTED, fresh_home, options, record, run_bench, runs_done, scripted_reply, size

fresh_home()

from qplan.llm import client  # noqa: E402
from qplan.llm.fake import scripted  # noqa: E402


def main() -> None:
    options(__doc__)
    latency, problems = size(0.25, 0.02), size(32, 4)
    work = Path(tempfile.mkdtemp(prefix="qplan-throughput-"))
    folder = work / "blocksworld"
    folder.mkdir()
    shutil.copyfile(ROOT / "domains/blocksworld/domain.pddl", folder / "domain.pddl")
    for i in range(1, problems + 1):
        shutil.copyfile(ROOT / f"domains/blocksworld/problems/p{i:03d}.pddl", folder / f"p{i:03d}.pddl")
    model = scripted(SCRIPTED)
    model.default, model.latency_s = scripted_reply, latency
    client.set_concurrency(16)
    client.import_litellm()  # a one-off import cost, kept out of the timings
    print(f"{problems} I/O runs, one model call of {latency} s each (scripted model)")
    for jobs in size((1, 4, 16), (1, 4)):
        elapsed, outcome = run_bench([folder], ["io"], work / f"j{jobs}", model=f"fake/{SCRIPTED}", jobs=jobs,
                                     cache="off")
        done = runs_done(outcome)
        ideal = min(jobs, problems) / latency
        record(f"bench_throughput.jobs{jobs}", done / elapsed, "/s", compared_with="latency-bound ideal",
               baseline=ideal, note=f"{done} I/O runs, {latency} s per model call")
    shutil.rmtree(work)


if __name__ == "__main__":
    main()
