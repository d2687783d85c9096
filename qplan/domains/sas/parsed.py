"""The lifted task as Fast Downward's translator parses it: objects, types, schemas, goal.

Grounding comes from the translator's SAS+ output (``translate.py``); this is the same
translator's parser run in our process, for what the grounded task forgets: object types
for error messages and the paper's action spelling, action schemas for the domain
description, static facts for rendering, and the goal as written.
"""

from __future__ import annotations

import contextlib
import io
import threading
from dataclasses import dataclass
from pathlib import Path

from qplan.core.errors import PDDLError
from qplan.domains.pddl.task import Atom, Domain, Problem, is_subtype

_lock = threading.Lock()


def _translator_modules():
    from fast_downward.translate import options, pddl, pddl_parser

    if options.options is None:
        # The parser reads a global options object; keep no-op actions, as the grounding does.
        options.set_options(["domain", "problem", "--keep-no-ops"])
    return pddl, pddl_parser


@dataclass
class Schema:
    name: str
    params: list[tuple[str, str]]  # (variable, type), the ones an action string names
    precondition: object  # a translator Condition
    effects: list  # translator Effects
    has_cost: bool


@dataclass
class ParsedTask:
    domain_name: str
    problem_name: str
    requirements: list[str]
    types: dict[str, str]  # type -> parent type
    objects: dict[str, str]  # object -> type (constants included)
    predicates: dict[str, tuple[str, ...]]  # name -> argument types
    schemas: dict[str, Schema]
    init: frozenset[Atom]
    goal: object  # a translator Condition
    derived: list[str]  # names of the domain's derived predicates

    def is_subtype(self, child: str, parent: str) -> bool:
        return is_subtype(self.types, child, parent)

    def goal_literals(self) -> list[tuple[bool, Atom]] | None:
        """The goal as (positive?, atom) pairs when it is a conjunction of literals, else None."""
        pddl, _ = _translator_modules()
        parts = self.goal.parts if isinstance(self.goal, pddl.Conjunction) else [self.goal]
        if isinstance(self.goal, pddl.Truth):
            return []
        out = []
        for part in parts:
            if not isinstance(part, pddl.Literal):
                return None
            out.append((not part.negated, (part.predicate, *part.args)))
        return out

    def shim(self, domain_path: str, problem_path: str) -> tuple[Domain, Problem]:
        """The same task in qplan's small dataclasses, so the shipped renderers read it."""
        domain = Domain(self.domain_name, dict(self.types), {}, dict(self.predicates), {},
                        typed=len(self.types) > 0, path=domain_path)
        literals = self.goal_literals() or []
        goal = tuple(atom for positive, atom in literals if positive)
        problem = Problem(self.problem_name, self.domain_name, dict(self.objects), self.init, goal,
                          path=problem_path)
        return domain, problem


def parse_task(domain: str | Path, problem: str | Path) -> ParsedTask:
    with _lock:
        pddl, pddl_parser = _translator_modules()
        quiet = threading.current_thread() is threading.main_thread()
        # Its warnings ("specified twice") go to stderr; in the main thread they are dropped.
        with contextlib.redirect_stderr(io.StringIO()) if quiet else contextlib.nullcontext():
            try:
                task = pddl_parser.open(domain_filename=str(domain), problem_filename=str(problem))
            except pddl_parser.ParseError as exc:
                raise PDDLError(_one_line(f"cannot read {problem} with {domain}: {exc}")) from exc
            except ValueError as exc:  # an unknown requirement
                raise PDDLError(_one_line(f"cannot read {domain}: {exc}")) from exc
            except SystemExit as exc:  # the parser exits when a file cannot be opened
                raise PDDLError(_one_line(str(exc))) from exc
    types = {t.name: (t.basetype_name or "object") for t in task.types if t.name != "object"}
    objects = {o.name: o.type_name for o in task.objects}
    derived = sorted({ax.name for ax in task.axioms})
    predicates = {p.name: tuple(a.type_name for a in p.arguments) for p in task.predicates
                  if p.name != "="}
    schemas = {}
    for action in task.actions:
        params = [(p.name, p.type_name) for p in action.parameters[:action.num_external_parameters]]
        schemas[action.name] = Schema(action.name, params, action.precondition, action.effects,
                                      action.cost is not None)
    init = frozenset((a.predicate, *a.args) for a in task.init
                     if isinstance(a, pddl.Atom) and a.predicate != "=")
    return ParsedTask(task.domain_name, task.problem_name,
                      list(task.requirements.requirements), types, objects, predicates, schemas, init,
                      task.goal, derived)


def _one_line(text: str) -> str:
    return " ".join(part.strip() for part in text.splitlines() if part.strip())


# -- text of conditions and effects, for the generic domain description --------

def condition_text(cond) -> str:
    from fast_downward.translate import pddl

    if isinstance(cond, pddl.Literal):
        atom = _call(cond.predicate, cond.args)
        if cond.predicate == "=" and len(cond.args) == 2:
            atom = f"{cond.args[0]} = {cond.args[1]}"
        return f"not {atom}" if cond.negated else atom
    if isinstance(cond, pddl.Truth):
        return "nothing"
    if isinstance(cond, pddl.Falsity):
        return "false"
    if isinstance(cond, pddl.Conjunction):
        return " and ".join(_paren(p) for p in cond.parts) or "nothing"
    if isinstance(cond, pddl.Disjunction):
        return " or ".join(_paren(p) for p in cond.parts)
    if isinstance(cond, (pddl.UniversalCondition, pddl.ExistentialCondition)):
        word = "for every" if isinstance(cond, pddl.UniversalCondition) else "for some"
        params = ", ".join(f"{_var(p.name)} ({p.type_name})" for p in cond.parameters)
        return f"{word} {params}: {condition_text(cond.parts[0])}"
    return str(cond)


def _paren(cond) -> str:
    from fast_downward.translate.pddl import conditions

    text = condition_text(cond)
    return f"({text})" if isinstance(cond, (conditions.JunctorCondition, conditions.QuantifiedCondition)) else text


def effect_text(effect) -> str:
    from fast_downward.translate import pddl

    lit = effect.literal
    text = ("not " if lit.negated else "") + _call(lit.predicate, lit.args)
    if not isinstance(effect.condition, pddl.Truth):
        text = f"{text} when {condition_text(effect.condition)}"
    if effect.parameters:
        params = ", ".join(_var(p.name) for p in effect.parameters)
        text = f"for every {params}: {text}"
    return text


def _var(name: str) -> str:
    return name.lstrip("?")


def _call(pred: str, args) -> str:
    return f"{pred}({','.join(_var(a) for a in args)})" if args else pred
