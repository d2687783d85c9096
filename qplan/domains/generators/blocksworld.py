"""Blocksworld problems with 3 to 5 blocks, as in PlanBench: random towers to random towers."""

from __future__ import annotations

import random

from qplan.domains.generators import GeneratedProblem, pddl_problem

NAMES = "abcdefgh"


def random_towers(rng: random.Random, blocks: list[str]) -> list[list[str]]:
    """Each block goes on the table or on top of an existing tower, at random."""
    order = blocks[:]
    rng.shuffle(order)
    towers: list[list[str]] = []
    for block in order:
        if towers and rng.random() < 0.6:
            rng.choice(towers).append(block)
        else:
            towers.append([block])
    return towers


def tower_facts(towers: list[list[str]]) -> list[str]:
    facts = []
    for tower in towers:
        facts.append(f"(ontable {tower[0]})")
        facts.extend(f"(on {upper} {lower})" for lower, upper in zip(tower, tower[1:], strict=False))
        facts.append(f"(clear {tower[-1]})")
    return facts


def generate(rng: random.Random, index: int) -> GeneratedProblem:
    count = rng.choice([3, 4, 5])
    blocks = list(NAMES[:count])
    start = random_towers(rng, blocks)
    while True:
        goal_towers = random_towers(rng, blocks)
        goal = [f for f in tower_facts(goal_towers) if f.startswith("(on ")]
        if not goal:
            goal = [f"(ontable {b})" for b in blocks]
        init = sorted(tower_facts(start)) + ["(handempty)"]
        if not set(goal) <= set(init):
            break
    name = f"bw-{count}-{index:03d}"
    pddl = pddl_problem(name, "blocksworld", [(blocks, None)], init, sorted(goal))
    return GeneratedProblem(name, pddl, {"blocks": count})
