"""Time the README's local-model example and `make demo`'s two bench commands.

    python benchmarks/readme_local_example.py [--demo]

Each command runs in a subprocess with a fresh QPLAN_HOME (so nothing comes from a cache);
wall time, the child's CPU time, the machine's load and the run's counts are printed. CPU time
is the better guide on a shared machine: with one busy core per thread, wall time approaches it.
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import tempfile
import time

from common import ROOT

README = ["solve", "domains/blocksworld/problems/p001.pddl", "--planner", "boomerang", "--model",
          "local/gemma3-270m", "--json"]


def timed(args: list[str], home: str) -> tuple[float, float, str]:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "qplan", *args], cwd=ROOT, capture_output=True, text=True,
                          env={**os.environ, "QPLAN_HOME": home, "PYTHONPATH": str(ROOT)})
    wall = time.perf_counter() - started
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, done.stdout


def main() -> None:
    load = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as home:
        wall, cpu, out = timed(README, home)
    result = json.loads(out)
    print(f"README example: {wall:.0f} s wall, {cpu:.0f} s CPU (load {load:.1f} on {os.cpu_count()} cores): "
          f"{result['status']}, {result['llm_calls']} calls, {result['steps']} decisions, "
          f"{result['prompt_tokens']}+{result['completion_tokens']} tokens")
    if "--demo" in sys.argv:
        with tempfile.TemporaryDirectory() as folder:
            total_wall = total_cpu = 0.0
            for args in demo_commands(folder):
                wall, cpu, _ = timed(args, os.path.join(folder, "home"))
                total_wall, total_cpu = total_wall + wall, total_cpu + cpu
                print(f"  {' '.join(args[:2])} ...: {wall:.0f} s wall, {cpu:.0f} s CPU")
        print(f"make demo's commands: {total_wall:.0f} s wall, {total_cpu:.0f} s CPU")


def demo_commands(folder: str) -> list[list[str]]:
    local = ["domains/blocksworld/problems/p001.pddl", "domains/grippers/problems/p001.pddl"]
    classical = [f"domains/{d}/problems/p{i:03d}.pddl" for d in ("blocksworld", "grippers", "logistics")
                 for i in range(1, 30)]
    return [
        ["bench", *local, "--planner", "boomerang,toi-dfs", "--model", "local/gemma3-270m", "--budget", "20",
         "--max-steps", "2", "-o", "format_retries=0", "--out", f"{folder}/local"],
        ["bench", *classical, "--planner", "classical", "--budget", "20", "--jobs", "2", "--out", f"{folder}/classical"],
        ["report", f"{folder}/local", f"{folder}/classical", "--reference", "paper", "--plots", f"{folder}/plots",
         "--html", f"{folder}/report.html"],
    ]


if __name__ == "__main__":
    main()
