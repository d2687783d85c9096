"""Readable text for any PDDL domain: the facts about each object, under that object.

Domains without their own wording (every IPC domain but four) are described by grouping
each fact under the object it is about (its first argument), with the object's type, so a
model reads "plane1 (airplane): at(plane1,city0), fuel(plane1,f2)" instead of one flat list.
Facts without arguments come first. The order is fixed, so a state always reads the same.
"""

from __future__ import annotations

from collections.abc import Iterable

from qplan.core.actions import atom_text

Atom = tuple[str, ...]


def grouped_facts(atoms: Iterable[Atom], objects: dict[str, str], negated: Iterable[Atom] = ()) -> list[str]:
    """One line per object with its facts; ``negated`` atoms are written as ``not ...``."""
    general: list[str] = []
    by_object: dict[str, list[str]] = {}
    for atom, text in [(a, atom_text(a)) for a in atoms] + [(a, "not " + atom_text(a)) for a in negated]:
        if len(atom) == 1:
            general.append(text)
        else:
            by_object.setdefault(atom[1], []).append(text)
    lines = [f"{text}." for text in sorted(general)]
    for obj in sorted(by_object):
        kind = objects.get(obj, "object")
        label = f"{obj} ({kind})" if kind != "object" else obj
        lines.append(f"{label}: {', '.join(sorted(by_object[obj]))}.")
    return lines


def render_state(atoms: Iterable[Atom], objects: dict[str, str]) -> str:
    lines = grouped_facts(atoms, objects)
    return "Facts that hold, by object:\n" + "\n".join(lines) if lines else "No fact holds."


def render_goal(atoms: Iterable[Atom], objects: dict[str, str], negated: Iterable[Atom] = ()) -> str:
    lines = grouped_facts(atoms, objects, negated)
    return "The goal is reached when, by object:\n" + "\n".join(lines) if lines else "The goal is empty."
