"""Transitions per second of the SAS+ world (Fast Downward's grounding) against the pddlgym world.

Both worlds replay the same (state, action) pairs, taken from seeded random walks on the same
shipped Blocksworld, Logistics and Gripper problems, in one run; the figure is the ratio of
their rates. Translation time per problem (the translator run in a child process, plus
reading its output) is reported beside it.

    python benchmarks/sas_world.py [--smoke]
"""

from __future__ import annotations

import random
import statistics
import time

from common import ROOT, options, record, size

from qplan.domains.pddl.world import PDDLWorld
from qplan.domains.sas.world import SASWorld

DOMAINS = ("blocksworld", "logistics", "gripper")


def walk(gym: PDDLWorld, sas: SASWorld, seed: int, steps: int) -> list[tuple[object, object, str]]:
    rng = random.Random(seed)
    g, s = gym.initial_state(), sas.initial_state()
    pairs = []
    for _ in range(steps):
        action = rng.choice(gym.valid_actions(g))
        pairs.append((g, s, action))
        g, s = gym.step(g, action), sas.step(s, action)
    return pairs


def rate(runs, passes: int) -> float:
    """Transitions per second over every (world, pairs) run: total count over total time, each
    run's time the fastest of ``passes`` (a shared machine slows some passes down)."""
    count, elapsed = 0, 0.0
    for world, pairs in runs:
        best = float("inf")
        for _ in range(passes):
            started = time.perf_counter()
            for state, action in pairs:
                world.step(state, action)
            best = min(best, time.perf_counter() - started)
        elapsed += best
        count += len(pairs)
    return count / elapsed


def main() -> None:
    options(__doc__)
    problems = [f"p{i:03d}.pddl" for i in size((10, 40, 70, 100), (10,))]
    steps = size(500, 40)
    print(f"{'domain':12} {'pddlgym tr/s':>13} {'sas tr/s':>10} {'ratio':>7} {'translate s/problem':>20}")
    ratios = []
    for domain in DOMAINS:
        folder = ROOT / "domains" / domain
        gym_pairs, sas_pairs, translate = [], [], []
        for seed, name in enumerate(problems):
            gym = PDDLWorld.from_files(folder / "domain.pddl", folder / "problems" / name)
            sas = SASWorld.from_files(folder / "domain.pddl", folder / "problems" / name)
            translate.append(sas.translate_s)
            pairs = walk(gym, sas, seed, steps)
            gym_pairs.append((gym, [(g, a) for g, _, a in pairs]))
            sas_pairs.append((sas, [(s, a) for _, s, a in pairs]))
        gym_rate, sas_rate = rate(gym_pairs, size(2, 1)), rate(sas_pairs, size(5, 1))
        ratios.append(sas_rate / gym_rate)
        print(f"{domain:12} {gym_rate:13.0f} {sas_rate:10.0f} {sas_rate / gym_rate:6.1f}x "
              f"{statistics.mean(translate):10.3f} (max {max(translate):.3f})")
        what = f"{len(problems)} problems x {steps} pairs"
        record(f"sas_world.{domain}.transitions_per_s", sas_rate, "/s", compared_with="pddlgym world",
               baseline=gym_rate, note=what)
        record(f"sas_world.{domain}.translate_s", statistics.mean(translate), "s",
               note=f"mean per problem, max {max(translate):.2f} s")
    print(f"SAS+ world / pddlgym world transitions per second: {statistics.mean(ratios):.1f}x on average "
          f"({len(problems)} problems x {steps} transitions per domain)")


if __name__ == "__main__":
    main()
