"""Gripper problems: one robot with two grippers, 2-3 rooms, 2-5 balls."""

from __future__ import annotations

import random

from qplan.domains.generators import GeneratedProblem, pddl_problem


def generate(rng: random.Random, index: int) -> GeneratedProblem:
    rooms = rng.choice([2, 3])
    balls = rng.choice([2, 3, 4, 5])
    room_names = [f"room{i}" for i in range(1, rooms + 1)]
    ball_names = [f"ball{i}" for i in range(1, balls + 1)]
    start = {b: rng.choice(room_names) for b in ball_names}
    while True:
        target = {b: rng.choice(room_names) for b in ball_names}
        if target != start:
            break
    init = [f"(at-robby {rng.choice(room_names)})", "(free left)", "(free right)"]
    init += [f"(at {b} {room})" for b, room in start.items()]
    goal = [f"(at {b} {room})" for b, room in target.items()]
    name = f"gripper-{rooms}-{balls}-{index:03d}"
    objects = [(room_names, "room"), (ball_names, "ball"), (["left", "right"], "gripper")]
    return GeneratedProblem(name, pddl_problem(name, "gripper", objects, init, goal),
                            {"rooms": rooms, "balls": balls})
