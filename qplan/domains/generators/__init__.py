"""Seeded problem generators. Each module exposes ``generate(rng, index) -> GeneratedProblem``."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class GeneratedProblem:
    name: str
    pddl: str
    params: dict[str, int] = field(default_factory=dict)


def pddl_problem(name: str, domain: str, objects: list[tuple[list[str], str | None]],
                 init: list[str], goal: list[str]) -> str:
    """Lay out a problem file; ``objects`` is a list of (names, type or None)."""
    obj_lines = []
    for names, typ in objects:
        obj_lines.append("    " + " ".join(names) + (f" - {typ}" if typ else ""))
    init_lines = "\n".join(f"    {fact}" for fact in init)
    goal_lines = "\n".join(f"      {fact}" for fact in goal)
    return (
        f"(define (problem {name})\n"
        f"  (:domain {domain})\n"
        f"  (:objects\n" + "\n".join(obj_lines) + ")\n"
        f"  (:init\n{init_lines})\n"
        f"  (:goal\n    (and\n{goal_lines})))\n"
    )
