"""The cooking simulator: transitions per second, and the search time for optimal lengths
(the ten task families; ``--all`` also the 100 shipped variants, several minutes: the
cheeseburger layouts dominate).

    python benchmarks/cooking_sim.py [--all] [--smoke]
"""

from __future__ import annotations

import argparse
import random
import time

from common import ROOT, options, record, size

from qplan.domains.cooking.search import optimal_plan
from qplan.domains.cooking.tasks import FAMILIES, FAMILY_DIR, load_task


def transitions_per_second(steps: int) -> float:
    world, _ = load_task(FAMILY_DIR / "cheese_burger.json")
    rng = random.Random(0)
    state = world.initial_state()
    pairs = []
    for _ in range(steps):
        action = rng.choice(world.valid_actions(state))
        pairs.append((state, action))
        state = world.step(state, action)
    started = time.perf_counter()
    for state, action in pairs:
        world.valid_actions(state)
        world.step(state, action)
    return steps / (time.perf_counter() - started)


def main() -> None:
    parser = argparse.ArgumentParser(description="the cooking simulator's speed")
    parser.add_argument("--all", action="store_true", help="also the 100 shipped variants (several minutes)")
    args = options(__doc__, parser)
    steps = size(20_000, 500)
    record("cooking.transitions_per_s", transitions_per_second(steps), "/s",
           note=f"valid actions + step, cheese_burger random walk of {steps}")
    families = size(FAMILIES, ("base_cut",))
    total = 0.0
    for family in families:
        world, _ = load_task(FAMILY_DIR / f"{family}.json")
        started = time.perf_counter()
        plan = optimal_plan(world)
        elapsed = time.perf_counter() - started
        total += elapsed
        print(f"  {family:<20} optimal {len(plan):>2} in {elapsed:6.2f} s")
    record("cooking.optimal_search_time", total, "s", note=f"A* optimal plans of {len(families)} task families")
    if args.all:
        started = time.perf_counter()
        files = sorted(p for p in (ROOT / "domains/cooking/problems").glob("*.json") if p.name != "meta.json")
        for path in files:
            optimal_plan(load_task(path)[0])
        record("cooking.optimal_search_time_variants", time.perf_counter() - started, "s",
               note=f"A* optimal plans of the {len(files)} shipped variants")


if __name__ == "__main__":
    main()
