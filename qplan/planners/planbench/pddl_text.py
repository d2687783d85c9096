"""The facts of a PDDL problem file that PlanBench's prompts are made of.

A small s-expression reader: the prompts need the objects, the initial atoms and the goal atoms
of a problem exactly as the file lists them (PlanBench's text sorts them itself), and the action
names of a domain file. Symbols are lower-cased, as PDDL is case-insensitive and PlanBench's
PDDL reader lower-cases them too.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from qplan.core.errors import PDDLError

_TOKEN = re.compile(r"\(|\)|[^\s()]+")


def _tree(text: str, where: str) -> list:
    text = re.sub(r";[^\n]*", "", text)
    stack: list[list] = [[]]
    for token in _TOKEN.findall(text):
        if token == "(":
            stack.append([])
        elif token == ")":
            if len(stack) == 1:
                raise PDDLError(f"{where}: unbalanced ')'")
            done = stack.pop()
            stack[-1].append(done)
        else:
            stack[-1].append(token.lower())
    if len(stack) != 1 or not stack[0]:
        raise PDDLError(f"{where}: not a PDDL s-expression")
    return stack[0][0]


def _section(tree: list, key: str) -> list | None:
    for part in tree:
        if isinstance(part, list) and part and part[0] == key:
            return part
    return None


def _atoms(expr: list) -> list[tuple[str, ...]]:
    """The atoms of a conjunction (or of a single atom)."""
    if expr and expr[0] == "and":
        return [a for part in expr[1:] for a in _atoms(part)]
    if expr and all(isinstance(x, str) for x in expr):
        return [tuple(expr)]
    raise PDDLError(f"a goal PlanBench's prompts cannot word: {expr!r}")


@dataclass(frozen=True)
class ProblemFacts:
    objects: list[str]
    init: list[tuple[str, ...]]
    goal: list[tuple[str, ...]]


def read_problem(path: Path) -> ProblemFacts:
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise PDDLError(f"cannot read problem {path}: {type(exc).__name__}") from None
    tree = _tree(text, str(path))
    objects = _section(tree, ":objects")
    init = _section(tree, ":init")
    goal = _section(tree, ":goal")
    if init is None or goal is None or len(goal) < 2:
        raise PDDLError(f"{path}: a problem needs :init and :goal")
    names = [o for o in (objects or [])[1:] if isinstance(o, str) and o != "-"]
    return ProblemFacts(objects=names, init=[tuple(a) for a in init[1:]], goal=_atoms(goal[1]))


def domain_actions(path: Path) -> dict[str, int]:
    """Action name -> number of parameters, in the order the domain file declares them."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise PDDLError(f"cannot read domain {path}: {type(exc).__name__}") from None
    actions: dict[str, int] = {}
    for part in _tree(text, str(path)):
        if isinstance(part, list) and len(part) > 1 and part[0] == ":action":
            # ":parameters" is a keyword followed by the list of variables.
            index = part.index(":parameters") if ":parameters" in part else -1
            params_list = part[index + 1] if 0 <= index < len(part) - 1 else []
            actions[part[1]] = sum(1 for p in params_list if isinstance(p, str) and p.startswith("?"))
    return actions


@dataclass(frozen=True)
class Schema:
    """A STRIPS action: parameters, and precondition, add and delete atoms over them."""

    params: tuple[str, ...]
    pre: tuple[tuple[str, ...], ...]
    add: tuple[tuple[str, ...], ...]
    delete: tuple[tuple[str, ...], ...]

    def ground(self, args: tuple[str, ...]) -> tuple[frozenset, frozenset, frozenset]:
        bind = dict(zip(self.params, args, strict=False))

        def sub(atoms):
            return frozenset(tuple(bind.get(x, x) for x in atom) for atom in atoms)

        return sub(self.pre), sub(self.add), sub(self.delete)


def _literals(expr: list) -> tuple[list[tuple[str, ...]], list[tuple[str, ...]]]:
    """(positive atoms, negated atoms) of a conjunction of literals."""
    if not expr:
        return [], []
    if expr[0] == "and":
        pos, neg = [], []
        for part in expr[1:]:
            p, n = _literals(part)
            pos += p
            neg += n
        return pos, neg
    if expr[0] == "not":
        return [], [tuple(expr[1])]
    return [tuple(expr)], []


def domain_schemas(path: Path) -> dict[str, Schema]:
    """The domain's STRIPS actions (positive preconditions; effects as add and delete lists)."""
    text = Path(path).read_text(encoding="utf-8")
    schemas = {}
    for part in _tree(text, str(path)):
        if not (isinstance(part, list) and len(part) > 1 and part[0] == ":action"):
            continue
        fields = {part[i]: part[i + 1] for i in range(2, len(part) - 1) if isinstance(part[i], str)}
        params = tuple(p for p in fields.get(":parameters", []) if isinstance(p, str) and p.startswith("?"))
        pre, _ = _literals(fields.get(":precondition", []))
        add, delete = _literals(fields.get(":effect", []))
        schemas[part[1]] = Schema(params, tuple(pre), tuple(add), tuple(delete))
    return schemas
