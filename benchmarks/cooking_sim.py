"""The cooking simulator: transitions per second, and the search time for optimal lengths
(the ten task families; ``--all`` also the 100 shipped variants, several minutes: the
cheeseburger layouts dominate).

    python benchmarks/cooking_sim.py [--all]
"""

from __future__ import annotations

import random
import sys
import time

from common import ROOT

from qplan.domains.cooking.search import optimal_plan
from qplan.domains.cooking.tasks import FAMILIES, FAMILY_DIR, load_task

STEPS = 20_000


def transitions_per_second() -> float:
    world, _ = load_task(FAMILY_DIR / "cheese_burger.json")
    rng = random.Random(0)
    state = world.initial_state()
    pairs = []
    for _ in range(STEPS):
        action = rng.choice(world.valid_actions(state))
        pairs.append((state, action))
        state = world.step(state, action)
    started = time.perf_counter()
    for state, action in pairs:
        world.valid_actions(state)
        world.step(state, action)
    return STEPS / (time.perf_counter() - started)


def main() -> None:
    print(f"cheese_burger random walk: {transitions_per_second():,.0f} transitions/s (valid actions + step)")
    total = 0.0
    for family in FAMILIES:
        world, _ = load_task(FAMILY_DIR / f"{family}.json")
        started = time.perf_counter()
        plan = optimal_plan(world)
        elapsed = time.perf_counter() - started
        total += elapsed
        print(f"  {family:<20} optimal {len(plan):>2} in {elapsed:6.2f} s")
    print(f"ten families: {total:.1f} s")
    if "--all" in sys.argv:
        started = time.perf_counter()
        files = sorted(p for p in (ROOT / "domains/cooking/problems").glob("*.json") if p.name != "meta.json")
        for path in files:
            optimal_plan(load_task(path)[0])
        print(f"{len(files)} shipped variants: {time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main()
