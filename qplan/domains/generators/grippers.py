"""Grippers problems: several robots with two grippers each; named grippers-<robots>-<rooms>-<balls>."""

from __future__ import annotations

import random

from qplan.domains.generators import GeneratedProblem, pddl_problem


def generate(rng: random.Random, index: int) -> GeneratedProblem:
    robots = rng.choice([1, 2, 2, 3])
    rooms = rng.choice([2, 3, 3, 4])
    balls = rng.choice([3, 4, 5])
    robot_names = [f"robot{i}" for i in range(1, robots + 1)]
    room_names = [f"room{i}" for i in range(1, rooms + 1)]
    ball_names = [f"ball{i}" for i in range(1, balls + 1)]
    gripper_names = [f"{side}gripper{i}" for i in range(1, robots + 1) for side in ("l", "r")]
    init = [f"(at-robby {r} {rng.choice(room_names)})" for r in robot_names]
    init += [f"(free robot{i} {side}gripper{i})" for i in range(1, robots + 1) for side in ("l", "r")]
    start = {b: rng.choice(room_names) for b in ball_names}
    init += [f"(at {b} {room})" for b, room in start.items()]
    while True:
        target = {b: rng.choice(room_names) for b in ball_names}
        if target != start:
            break
    goal = [f"(at {b} {room})" for b, room in target.items()]
    name = f"grippers-{robots}-{rooms}-{balls}-{index:03d}"
    objects = [(robot_names, "robot"), (gripper_names, "gripper"), (room_names, "room"), (ball_names, "ball")]
    return GeneratedProblem(name, pddl_problem(name, "grippers", objects, init, goal),
                            {"robots": robots, "rooms": rooms, "balls": balls})
