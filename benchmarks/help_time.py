"""Wall time of `qplan --help` (it must not import pddlgym, litellm or matplotlib) and of
`import qplan`, each against a bare Python start-up (`python -c pass`) measured alongside.

    python benchmarks/help_time.py [--smoke]
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time
from pathlib import Path

from common import ROOT, options, record, size


def median_ms(cmd: list[str], runs: int) -> float:
    times = []
    for _ in range(runs):
        started = time.perf_counter()
        subprocess.run(cmd, capture_output=True, check=True, cwd=ROOT)
        times.append(time.perf_counter() - started)
    return statistics.median(times) * 1000


def main() -> None:
    options(__doc__)
    runs = size(10, 2)
    exe = Path(sys.executable).parent / "qplan"
    help_cmd = [str(exe), "--help"] if exe.exists() else [sys.executable, "-m", "qplan", "--help"]
    bare = median_ms([sys.executable, "-c", "pass"], runs)
    record("startup.python_bare", bare, "ms", note=f"median of {runs}")
    record("startup.qplan_help", median_ms(help_cmd, runs), "ms", compared_with="python -c pass", baseline=bare,
           note=f"median of {runs}")
    record("startup.import_qplan", median_ms([sys.executable, "-c", "import qplan"], runs), "ms",
           compared_with="python -c pass", baseline=bare, note=f"median of {runs}")


if __name__ == "__main__":
    main()
