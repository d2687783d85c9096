"""Deterministic English descriptions of PDDL states and goals.

Blocksworld, Gripper, Grippers and Logistics get their own wording (it works for qplan's
domain files and for PlanBench's and the paper's); any other domain falls back to one
sentence per fact. Sentences are sorted, so the same state always reads the same.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from pathlib import Path

from qplan.core.actions import atom_text
from qplan.domains.generic_render import render_goal, render_state
from qplan.domains.pddl.task import Atom, Domain, Problem

LOGISTICS_KINDS = ("truck", "airplane", "package", "airport", "location", "city")
_UNARY_KIND = {"obj": "package", "truck": "truck", "airplane": "airplane", "location": "location",
               "airport": "airport", "city": "city"}


def renderer_for(domain: Domain) -> str:
    preds = domain.predicates
    if {"on", "ontable", "clear", "handempty", "holding"} <= set(preds):
        return "blocksworld"
    if {"at-robby", "free", "carry"} <= set(preds):
        return "grippers" if len(preds["at-robby"]) == 2 else "gripper"
    if {"at", "in", "in-city"} <= set(preds):
        return "logistics"
    return "generic"


# -- Blocksworld ----------------------------------------------------------------

def _blocksworld(facts: Iterable[Atom]) -> list[str]:
    out = []
    for atom in facts:
        pred, args = atom[0], atom[1:]
        if pred == "on":
            out.append(f"block {args[0]} is on top of block {args[1]}")
        elif pred == "ontable":
            out.append(f"block {args[0]} is on the table")
        elif pred == "clear":
            out.append(f"block {args[0]} is clear")
        elif pred == "holding":
            out.append(f"the hand is holding block {args[0]}")
        elif pred == "handempty":
            out.append("the hand is empty")
        else:
            out.append(_generic_fact(atom))
    return out


# -- Gripper / Grippers -----------------------------------------------------------

def _gripper(facts: Iterable[Atom]) -> list[str]:
    out = []
    for atom in facts:
        pred, args = atom[0], atom[1:]
        if pred == "at-robby" and len(args) == 1:
            out.append(f"the robot is in {args[0]}")
        elif pred == "at-robby":
            out.append(f"robot {args[0]} is in {args[1]}")
        elif pred == "at":
            out.append(f"ball {args[0]} is in {args[1]}")
        elif pred == "free" and len(args) == 1:
            out.append(f"gripper {args[0]} is free")
        elif pred == "free":
            out.append(f"gripper {args[1]} of robot {args[0]} is free")
        elif pred == "carry" and len(args) == 2:
            out.append(f"gripper {args[1]} is holding ball {args[0]}")
        elif pred == "carry":
            out.append(f"robot {args[0]} is holding ball {args[1]} in gripper {args[2]}")
        else:
            out.append(_generic_fact(atom))
    return out


# -- Logistics ------------------------------------------------------------------

def logistics_kinds(domain: Domain, problem: Problem) -> dict[str, str]:
    """What each object is (truck, package, ...), from its type or from unary facts."""
    kinds: dict[str, str] = {}
    for obj, typ in {**domain.constants, **problem.objects}.items():
        for kind in LOGISTICS_KINDS:
            if domain.is_subtype(typ, kind) and kind in domain.types:
                kinds[obj] = kind
                break
    for atom in sorted(problem.init):
        if len(atom) == 2 and atom[0] in _UNARY_KIND:
            kind = _UNARY_KIND[atom[0]]
            # An airport is also a location; keep the more specific word.
            if kinds.get(atom[1]) != "airport":
                kinds[atom[1]] = kind
    return kinds


def _logistics(facts: Iterable[Atom], kinds: dict[str, str]) -> list[str]:
    out = []

    def name(obj: str) -> str:
        return f"{kinds.get(obj, 'object')} {obj}"

    for atom in facts:
        pred, args = atom[0], atom[1:]
        if pred == "at":
            out.append(f"{name(args[0])} is at {name(args[1])}")
        elif pred == "in":
            out.append(f"{name(args[0])} is in {name(args[1])}")
        elif pred == "in-city":
            out.append(f"{name(args[0])} is in city {args[1]}")
        elif len(atom) == 2 and atom[0] in _UNARY_KIND:
            continue  # the object's kind is already in its name
        else:
            out.append(_generic_fact(atom))
    return out


# -- Generic ----------------------------------------------------------------------

def _generic_fact(atom: Atom) -> str:
    return f"{atom_text(atom)} is true"


def _generic(facts: Iterable[Atom]) -> list[str]:
    return [_generic_fact(a) for a in facts]


def _sentences(lines: list[str]) -> str:
    return "\n".join(line[0].upper() + line[1:] + "." for line in sorted(set(lines)))


class Renderer:
    """Turns states and goals of one problem into text."""

    def __init__(self, domain: Domain, problem: Problem):
        self.style = renderer_for(domain)
        self.problem = problem
        self._objects = {**domain.constants, **problem.objects}
        self._fn: Callable[[Iterable[Atom]], list[str]]
        if self.style == "blocksworld":
            self._fn = _blocksworld
        elif self.style in ("gripper", "grippers"):
            self._fn = _gripper
        elif self.style == "logistics":
            kinds = logistics_kinds(domain, problem)
            self._fn = lambda facts: _logistics(facts, kinds)
        else:
            self._fn = _generic

    def state(self, state: frozenset[Atom]) -> str:
        if self.style == "generic":
            return render_state(state, self._objects)
        return _sentences(self._fn(sorted(state)))

    def goal(self) -> str:
        if self.style == "generic":
            return render_goal(self.problem.goal, self._objects)
        return _sentences(self._fn(sorted(self.problem.goal)))


DESCRIPTIONS = Path(__file__).parent / "descriptions"


def domain_description(style: str, domain: Domain, variant: str = "") -> str:
    """The shipped description of a known domain, or one built from the action schemas."""
    for name in ([f"{style}_{variant}"] if variant else []) + [style]:
        path = DESCRIPTIONS / f"{name}.txt"
        if path.is_file():
            return path.read_text().strip()
    lines = [f"PDDL domain {domain.name}. The task is to reach a state where every goal fact holds.", "",
             "Actions (write them exactly in this form):"]
    for schema in sorted(domain.schemas.values(), key=lambda s: s.name):
        params = ",".join(v.lstrip("?") for v, _ in schema.params)
        needs = ", ".join(atom_text(a).replace("?", "") for a in schema.pre) or "nothing"
        lines.append(f"- {schema.name}({params}): requires {needs}")
    return "\n".join(lines)
