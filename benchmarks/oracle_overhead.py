"""Transitions per second through BudgetedOracle against raw pddlgym get_successor_state.

Both replay the same (state, action) pairs, taken from random walks on shipped problems,
so the difference is what qplan adds per query: parsing, the valid-action check, memory,
trace records and the conversion to and from pddlgym's literals.

    python benchmarks/oracle_overhead.py [--smoke]
"""

from __future__ import annotations

import random
import time

from common import ROOT, options, record, size

from qplan.core.oracle import BudgetedOracle
from qplan.domains.load import load_problem


def pairs(world, rng: random.Random, count: int):
    """A seeded random walk through the world's own (public) transitions."""
    out, state = [], world.initial_state()
    for _ in range(count):
        action = rng.choice(world.valid_actions(state))
        out.append((state, action))
        state = world.step(state, action)
    return out


def main() -> None:
    options(__doc__)
    queries = size(3000, 60)
    print(f"{'domain':<12} {'raw pddlgym/s':>14} {'oracle/s':>10} {'added per query':>16}")
    for domain in ("blocksworld", "grippers", "logistics"):
        loaded = load_problem(ROOT / "domains" / domain / "problems" / "p010.pddl")
        world = loaded.world
        work = pairs(world, random.Random(0), queries)
        bridge = world._gym
        gym_inputs = [(bridge.to_state(s), bridge.action(world._by_text[a])) for s, a in work]

        oracle = BudgetedOracle(world, budget=None)
        raw = through = float("inf")
        # The fastest of a few alternating passes: the first pass warms pddlgym's own caches for
        # both loops, and a shared machine slows some passes down.
        for _ in range(size(3, 1)):
            started = time.perf_counter()
            for gym_state, gym_action in gym_inputs:
                bridge.core.get_successor_state(gym_state, gym_action, bridge.domain,
                                                raise_error_on_invalid_action=True)
            raw = min(raw, time.perf_counter() - started)
            started = time.perf_counter()
            for state, action in work:
                oracle._memory.clear()  # every query is a fresh transition, as in the raw loop
                oracle.query(state, action)
            through = min(through, time.perf_counter() - started)
        added_ms = (through - raw) / queries * 1000
        print(f"{domain:<12} {queries / raw:>14.0f} {queries / through:>10.0f} {added_ms:>13.3f} ms")
        record(f"oracle.{domain}.transitions_per_s", queries / through, "/s", compared_with="raw pddlgym",
               baseline=queries / raw, note=f"{queries} queries, p010")
        record(f"oracle.{domain}.added_per_query", added_ms, "ms", note="oracle time minus raw pddlgym time")


if __name__ == "__main__":
    main()
