"""Time the README's local-model example and `make demo`'s two bench commands.

    python benchmarks/readme_local_example.py [--demo] [--smoke]

Each command runs in a subprocess with a fresh QPLAN_HOME (so nothing comes from a cache);
wall time, the child's CPU time, the machine's load and the run's counts are printed. CPU time
is the better guide on a shared machine: with one busy core per thread, wall time approaches it.
``--smoke`` times the same way a classical solve of the README's problem instead (the local model
takes minutes, not seconds).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

from common import ROOT, options, record

README = ["solve", "domains/blocksworld/problems/p001.pddl", "--planner", "boomerang", "--model",
          "local/gemma3-270m", "--json"]
SMOKE = ["solve", "domains/blocksworld/problems/p001.pddl", "--planner", "classical", "--json"]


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
    parser = argparse.ArgumentParser(description="the README's local-model example, timed")
    parser.add_argument("--demo", action="store_true", help="and make demo's commands")
    args = options(__doc__, parser)
    load = os.getloadavg()[0]
    name = "readme.classical_solve" if args.smoke else "readme.local_example"
    with tempfile.TemporaryDirectory() as home:
        wall, cpu, out = timed(SMOKE if args.smoke else README, home)
    result = json.loads(out)
    print(f"{' '.join((SMOKE if args.smoke else README)[:4])}: {wall:.0f} s wall, {cpu:.0f} s CPU "
          f"(load {load:.1f} on {os.cpu_count()} cores): "
          f"{result['status']}, {result['llm_calls']} calls, {result['steps']} decisions, "
          f"{result['prompt_tokens']}+{result['completion_tokens']} tokens")
    record(f"{name}.wall", wall, "s", compared_with="its CPU time", baseline=cpu,
           note=f"status {result['status']}, load {load:.1f} before")
    if args.demo:
        with tempfile.TemporaryDirectory() as folder:
            total_wall = total_cpu = 0.0
            for args in demo_commands(folder):
                wall, cpu, _ = timed(args, os.path.join(folder, "home"))
                total_wall, total_cpu = total_wall + wall, total_cpu + cpu
                print(f"  {' '.join(args[:2])} ...: {wall:.0f} s wall, {cpu:.0f} s CPU")
        record("readme.make_demo.wall", total_wall, "s", compared_with="its CPU time", baseline=total_cpu,
               note="make demo's three commands, fresh QPLAN_HOME")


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
