"""What qplan adds to a classical run: `qplan solve --planner classical` against Fast Downward's
own driver invoked directly with the same search (greedy best-first with LM-cut), both as a
fresh process on the same files, so each includes its start-up and the translator.

    python benchmarks/classical_overhead.py [--smoke]
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common import ROOT, options, record, size

from qplan.core.fastdownward import driver_path, search_config

SEARCH = search_config("gbfs", "lmcut")


def problems() -> list[tuple[Path, Path]]:
    shipped = [(ROOT / "domains" / d / "domain.pddl", ROOT / "domains" / d / "problems" / "p050.pddl")
               for d in ("blocksworld", "logistics", "grippers")]
    ipc = [(ROOT / "tests/data/ipc" / d / "domain.pddl", next((ROOT / "tests/data/ipc" / d).glob("p01*.pddl")))
           for d in ("depot", "satellite")]
    return size(shipped + ipc, shipped[:1])


def wall(cmd: list[str], cwd: Path) -> tuple[float, str]:
    started = time.perf_counter()
    done = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=600)
    elapsed = time.perf_counter() - started
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd[:4])} ... exited {done.returncode}: {done.stderr[-500:]}")
    return elapsed, done.stdout


def main() -> None:
    options(__doc__)
    repeats = size(3, 1)
    qplan_walls, fd_walls = [], []
    with tempfile.TemporaryDirectory(prefix="qplan-classical-overhead-") as work:
        for domain, problem in problems():
            ours, theirs = [], []
            for _ in range(repeats):
                seconds, out = wall([sys.executable, "-m", "qplan", "solve", str(problem), "--domain", str(domain),
                                     "--planner", "classical", "--budget", "1000000", "--json"], Path(work))
                assert json.loads(out)["status"] == "solved", out
                ours.append(seconds)
                seconds, _ = wall([sys.executable, str(driver_path()), str(domain), str(problem), "--search", SEARCH],
                                  Path(work))
                theirs.append(seconds)
            qplan_walls.append(statistics.median(ours))
            fd_walls.append(statistics.median(theirs))
            print(f"  {domain.parent.name}/{problem.name}: qplan {qplan_walls[-1]:.2f} s, "
                  f"Fast Downward {fd_walls[-1]:.2f} s")
    mean_ours, mean_fd = statistics.mean(qplan_walls), statistics.mean(fd_walls)
    what = f"{len(qplan_walls)} problems, median of {repeats} runs each, process start included"
    record("classical.qplan_solve.wall", mean_ours, "s", compared_with="Fast Downward's driver directly",
           baseline=mean_fd, note=what)
    record("classical.qplan_solve.added", mean_ours - mean_fd, "s", note="qplan's wall time minus Fast Downward's")


if __name__ == "__main__":
    main()
