"""Wall time of `qplan --help` (it must not import pddlgym, litellm or matplotlib).

    python benchmarks/help_time.py
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time
from pathlib import Path

RUNS = 10


def main() -> None:
    exe = Path(sys.executable).parent / "qplan"
    cmd = [str(exe), "--help"] if exe.exists() else [sys.executable, "-m", "qplan", "--help"]
    times = []
    for _ in range(RUNS):
        started = time.perf_counter()
        subprocess.run(cmd, capture_output=True, check=True)
        times.append(time.perf_counter() - started)
    print(f"qplan --help: median {statistics.median(times) * 1000:.0f} ms, "
          f"min {min(times) * 1000:.0f} ms, max {max(times) * 1000:.0f} ms over {RUNS} runs")


if __name__ == "__main__":
    main()
