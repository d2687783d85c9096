"""A tiny STRIPS(+typing) task model read from PDDL, and its grounding.

An operator is three frozensets of ground atoms (pre, add, delete); applying it is
``(state - delete) | add``. Atoms are tuples such as ``("on", "a", "b")``. This model
lists the valid actions of a state and describes problems; transitions of the world
model itself go through pddlgym (see ``world.py``).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from pathlib import Path

from qplan.core.actions import format_action
from qplan.core.errors import InputFileError, PDDLError
from qplan.domains.bounds import Clock
from qplan.domains.bounds import current as current_limits
from qplan.domains.pddl.sexpr import SExpr, parse

Atom = tuple[str, ...]
SUPPORTED_REQUIREMENTS = {":strips", ":typing"}
_CHECK_EVERY = 4096  # bindings between two looks at the clock and the memory in use


@dataclass(frozen=True)
class Schema:
    name: str
    params: tuple[tuple[str, str], ...]  # (variable, type)
    pre: tuple[Atom, ...]
    add: tuple[Atom, ...]
    delete: tuple[Atom, ...]


def is_subtype(types: dict[str, str], child: str, parent: str) -> bool:
    """Whether ``child`` is ``parent`` or below it in ``types`` (type -> its parent type)."""
    seen = set()
    while child not in seen:
        if child == parent:
            return True
        seen.add(child)
        child = types.get(child, "object")
    return parent == "object"


@dataclass
class Domain:
    name: str
    types: dict[str, str]  # type -> parent type ("object" is the root)
    constants: dict[str, str]
    predicates: dict[str, tuple[str, ...]]
    schemas: dict[str, Schema]
    typed: bool
    path: str = ""

    def is_subtype(self, child: str, parent: str) -> bool:
        return is_subtype(self.types, child, parent)


@dataclass
class Problem:
    name: str
    domain_name: str
    objects: dict[str, str]  # name -> type, in file order
    init: frozenset[Atom]
    goal: tuple[Atom, ...]
    path: str = ""


@dataclass(frozen=True, order=True)
class Operator:
    text: str
    name: str = field(compare=False)
    args: tuple[str, ...] = field(compare=False)
    pre: frozenset[Atom] = field(compare=False)
    add: frozenset[Atom] = field(compare=False)
    delete: frozenset[Atom] = field(compare=False)

    def applicable(self, state: frozenset[Atom]) -> bool:
        return self.pre <= state

    def apply(self, state: frozenset[Atom]) -> frozenset[Atom]:
        return (state - self.delete) | self.add


def read_text(path: str | Path, what: str) -> str:
    p = Path(path)
    if not p.is_file():
        raise InputFileError(f"{what} file not found: {p}")
    try:
        return p.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise InputFileError(f"cannot read {what} file {p}: {exc.strerror}") from exc


# -- parsing ----------------------------------------------------------------

def _typed_list(items: list, src: str, line: int, default: str = "object") -> list[tuple[str, str]]:
    """``x y - t z`` -> [(x, t), (y, t), (z, object)]."""
    out: list[tuple[str, str]] = []
    pending: list[str] = []
    i = 0
    while i < len(items):
        item = items[i]
        if isinstance(item, list):
            raise PDDLError(f"{src}:{getattr(item, 'line', line)}: unexpected '(' in a typed list (either-types are not supported)")
        if item == "-":
            if i + 1 >= len(items) or isinstance(items[i + 1], list):
                raise PDDLError(f"{src}:{line}: '-' must be followed by a type name")
            out.extend((name, items[i + 1]) for name in pending)
            pending = []
            i += 2
            continue
        pending.append(item)
        i += 1
    out.extend((name, default) for name in pending)
    return out


def _atom(expr, src: str, what: str) -> Atom:
    if not isinstance(expr, list) or not expr or isinstance(expr[0], list):
        raise PDDLError(f"{src}:{getattr(expr, 'line', '?')}: expected an atom like (pred arg ...) in {what}")
    if any(isinstance(x, list) for x in expr[1:]):
        raise PDDLError(f"{src}:{expr.line}: nested expression inside atom ({expr[0]} ...) in {what}")
    return tuple(expr)


def _conjunction(expr, src: str, what: str, allow_negative: bool) -> tuple[list[Atom], list[Atom]]:
    """Positive and negative atoms of an atom or (and ...) of atoms."""
    if isinstance(expr, list) and not expr:
        return [], []
    if isinstance(expr, list) and expr and expr[0] == "and":
        parts = expr[1:]
    else:
        parts = [expr]
    positive: list[Atom] = []
    negative: list[Atom] = []
    for part in parts:
        if isinstance(part, list) and part and part[0] == "not":
            if not allow_negative:
                raise PDDLError(f"{src}:{part.line}: negative condition in {what} (only STRIPS is supported)")
            if len(part) != 2:
                raise PDDLError(f"{src}:{part.line}: (not ...) takes one atom")
            negative.append(_atom(part[1], src, what))
        elif isinstance(part, list) and part and part[0] in ("or", "imply", "exists", "forall", "when", "="):
            raise PDDLError(f"{src}:{part.line}: '{part[0]}' in {what} is not supported (STRIPS with typing only)")
        else:
            positive.append(_atom(part, src, what))
    return positive, negative


def _sections(expr: SExpr, src: str, kind: str) -> tuple[str, list]:
    if not expr or expr[0] != "define":
        raise PDDLError(f"{src}:{expr.line}: expected (define ({kind} NAME) ...)")
    if len(expr) < 2 or not isinstance(expr[1], list) or len(expr[1]) != 2 or expr[1][0] != kind:
        other = "problem" if kind == "domain" else "domain"
        if len(expr) > 1 and isinstance(expr[1], list) and expr[1] and expr[1][0] == other:
            raise PDDLError(f"{src}: this is a {other} file, expected a {kind} file")
        raise PDDLError(f"{src}:{expr.line}: expected ({kind} NAME) after define")
    return expr[1][1], expr[2:]


def parse_domain(text: str, src: str = "<domain>") -> Domain:
    name, sections = _sections(parse(text, src), src, "domain")
    types: dict[str, str] = {}
    constants: dict[str, str] = {}
    predicates: dict[str, tuple[str, ...]] = {}
    schemas: dict[str, Schema] = {}
    typed = False
    for sec in sections:
        if not isinstance(sec, list) or not sec or isinstance(sec[0], list):
            raise PDDLError(f"{src}:{getattr(sec, 'line', '?')}: expected a (:section ...) in the domain")
        head = sec[0]
        if head == ":requirements":
            unsupported = [r for r in sec[1:] if r not in SUPPORTED_REQUIREMENTS]
            if unsupported:
                raise PDDLError(f"{src}:{sec.line}: requirement {unsupported[0]} is not supported (STRIPS with typing only)")
            typed = typed or ":typing" in sec[1:]
        elif head == ":types":
            typed = True
            for t, parent in _typed_list(sec[1:], src, sec.line):
                if t != "object":
                    types[t] = parent
        elif head == ":constants":
            constants.update(_typed_list(sec[1:], src, sec.line))
        elif head == ":predicates":
            for pred in sec[1:]:
                if not isinstance(pred, list) or not pred or isinstance(pred[0], list):
                    raise PDDLError(f"{src}:{sec.line}: malformed predicate declaration")
                predicates[pred[0]] = tuple(t for _, t in _typed_list(pred[1:], src, pred.line))
        elif head == ":action":
            schema = _parse_action(sec, src)
            schemas[schema.name] = schema
        elif head in (":functions", ":derived", ":durative-action", ":constraints"):
            raise PDDLError(f"{src}:{sec.line}: {head} is not supported (STRIPS with typing only)")
        else:
            raise PDDLError(f"{src}:{sec.line}: unknown domain section {head}")
    if not schemas:
        raise PDDLError(f"{src}: the domain defines no actions")
    domain = Domain(name, types, constants, predicates, schemas, typed)
    for schema in schemas.values():
        _check_schema(domain, schema, src)
    return domain


def _parse_action(sec: SExpr, src: str) -> Schema:
    if len(sec) < 2 or isinstance(sec[1], list):
        raise PDDLError(f"{src}:{sec.line}: :action needs a name")
    name = sec[1]
    fields: dict[str, object] = {}
    i = 2
    while i < len(sec):
        key = sec[i]
        if isinstance(key, list) or not key.startswith(":") or i + 1 >= len(sec):
            raise PDDLError(f"{src}:{sec.line}: malformed action {name}: expected :parameters, :precondition, :effect")
        fields[key] = sec[i + 1]
        i += 2
    unknown = [k for k in fields if k not in (":parameters", ":precondition", ":effect")]
    if unknown:
        raise PDDLError(f"{src}:{sec.line}: action {name} has unknown field {unknown[0]}")
    params_expr = fields.get(":parameters", [])
    if not isinstance(params_expr, list):
        raise PDDLError(f"{src}:{sec.line}: :parameters of {name} must be a list")
    params = tuple(_typed_list(list(params_expr), src, sec.line))
    if any(not v.startswith("?") for v, _ in params):
        raise PDDLError(f"{src}:{sec.line}: parameters of {name} must start with '?'")
    pre, _ = _conjunction(fields.get(":precondition", []), src, f"the precondition of {name}", allow_negative=False)
    if ":effect" not in fields:
        raise PDDLError(f"{src}:{sec.line}: action {name} has no :effect")
    add, delete = _conjunction(fields[":effect"], src, f"the effect of {name}", allow_negative=True)
    return Schema(name, params, tuple(pre), tuple(add), tuple(delete))


def _check_schema(domain: Domain, schema: Schema, src: str) -> None:
    variables = {v for v, _ in schema.params}
    for atom in (*schema.pre, *schema.add, *schema.delete):
        pred, args = atom[0], atom[1:]
        if pred not in domain.predicates:
            raise PDDLError(f"{src}: action {schema.name} uses undeclared predicate {pred}")
        if len(args) != len(domain.predicates[pred]):
            raise PDDLError(f"{src}: action {schema.name} uses {pred} with {len(args)} arguments, declared with {len(domain.predicates[pred])}")
        for arg in args:
            if arg.startswith("?") and arg not in variables:
                raise PDDLError(f"{src}: action {schema.name} uses {arg}, which is not one of its parameters")
            if not arg.startswith("?") and arg not in domain.constants:
                raise PDDLError(f"{src}: action {schema.name} uses unknown constant {arg}")


def parse_problem(text: str, domain: Domain, src: str = "<problem>") -> Problem:
    name, sections = _sections(parse(text, src), src, "problem")
    domain_name = None
    objects: dict[str, str] = {}
    init: set[Atom] = set()
    goal: tuple[Atom, ...] | None = None
    for sec in sections:
        if not isinstance(sec, list) or not sec or isinstance(sec[0], list):
            raise PDDLError(f"{src}:{getattr(sec, 'line', '?')}: expected a (:section ...) in the problem")
        head = sec[0]
        if head == ":domain":
            domain_name = sec[1] if len(sec) == 2 else None
        elif head == ":objects":
            objects.update(_typed_list(sec[1:], src, sec.line))
        elif head == ":init":
            for fact in sec[1:]:
                init.add(_atom(fact, src, ":init"))
        elif head == ":goal":
            if len(sec) != 2:
                raise PDDLError(f"{src}:{sec.line}: :goal takes one expression")
            positive, _ = _conjunction(sec[1], src, "the goal", allow_negative=False)
            goal = tuple(positive)
        elif head == ":requirements":
            continue
        elif head == ":metric":
            raise PDDLError(f"{src}:{sec.line}: :metric is not supported")
        else:
            raise PDDLError(f"{src}:{sec.line}: unknown problem section {head}")
    if domain_name != domain.name:
        raise PDDLError(f"{src}: problem is for domain {domain_name!r} but the domain file defines {domain.name!r}")
    if goal is None:
        raise PDDLError(f"{src}: the problem has no :goal")
    all_objects = {**domain.constants, **objects}
    for obj, typ in all_objects.items():
        if typ != "object" and typ not in domain.types:
            raise PDDLError(f"{src}: object {obj} has undeclared type {typ}")
    for where, atoms in ((":init", init), (":goal", goal)):
        for atom in sorted(atoms):
            pred, args = atom[0], atom[1:]
            if pred not in domain.predicates:
                raise PDDLError(f"{src}: {where} uses undeclared predicate {pred}")
            if len(args) != len(domain.predicates[pred]):
                raise PDDLError(f"{src}: {where} has ({' '.join(atom)}) with {len(args)} arguments; {pred} takes {len(domain.predicates[pred])}")
            for arg in args:
                if arg not in all_objects:
                    raise PDDLError(f"{src}: {where} mentions unknown object {arg}")
    return Problem(name, domain_name, objects, frozenset(init), goal)


@functools.lru_cache(maxsize=32)
def _parsed_domain(path: str, text: str) -> Domain:
    """The problems of a folder share their domain file: read each time (an edit is seen),
    parsed once per text."""
    parsed = parse_domain(text, path)
    parsed.path = path
    return parsed


def load_domain(path: str | Path) -> Domain:
    parsed = _parsed_domain(str(path), read_text(path, "domain"))
    # a copy of its own for each caller; the schemas are frozen
    return Domain(parsed.name, dict(parsed.types), dict(parsed.constants), dict(parsed.predicates),
                  dict(parsed.schemas), parsed.typed, parsed.path)


def load_problem(path: str | Path, domain: Domain) -> Problem:
    problem = parse_problem(read_text(path, "problem"), domain, str(path))
    problem.path = str(path)
    return problem


# -- grounding ----------------------------------------------------------------

def ground(domain: Domain, problem: Problem, clock: Clock | None = None) -> list[Operator]:
    """Ground every action whose preconditions are reachable in the relaxed problem.

    Operators are returned sorted by their canonical text, so the order of valid actions
    never depends on hashing. ``clock`` (default: the current load limits) stops grounding
    with LoadLimitError at the deadline or the memory cap.
    """
    clock = clock or current_limits().start()
    what = f"grounding {problem.path or problem.name}"
    tried = 0
    objects = {**domain.constants, **problem.objects}
    by_type: dict[str, list[str]] = {}
    for param_type in {t for s in domain.schemas.values() for _, t in s.params}:
        by_type[param_type] = sorted(o for o, t in objects.items() if domain.is_subtype(t, param_type))

    reachable: set[Atom] = set(problem.init)
    operators: dict[str, Operator] = {}
    done: set[tuple[str, ...]] = set()
    changed = True
    while changed:
        changed = False
        index = _index(reachable)
        for schema in domain.schemas.values():
            for binding in _bindings(schema, index, by_type):
                tried += 1
                if tried % _CHECK_EVERY == 0:
                    clock.check(what, f"{len(operators):,} actions grounded")
                key = (schema.name, *(binding[v] for v, _ in schema.params))
                if key in done:  # found again in a later round: nothing new
                    continue
                done.add(key)
                op = _instantiate(schema, binding)
                if op.text in operators:
                    continue
                operators[op.text] = op
                if not op.add <= reachable:
                    reachable |= op.add
                    changed = True
    return sorted(operators.values())


def _index(facts: set[Atom]) -> dict[str, list[Atom]]:
    index: dict[str, list[Atom]] = {}
    for fact in sorted(facts):
        index.setdefault(fact[0], []).append(fact)
    return index


def _bindings(schema: Schema, index: dict[str, list[Atom]], by_type: dict[str, list[str]]):
    """Every binding of the schema's variables that makes all its preconditions facts of
    ``index``, by joining the preconditions one at a time.

    Each precondition looks its facts up by the values already fixed (constants and variables
    bound by earlier preconditions), so a join step touches only facts that fit.
    """
    types = dict(schema.params)
    allowed = {v: set(by_type.get(t, ())) for v, t in schema.params}
    steps = []
    bound: set[str] = set()
    left = list(schema.pre)
    while left:
        # Next, a precondition joined to what is bound already, binding few new variables and
        # having few facts: the join stays small. (Cheap to rank: no pass over the facts.)
        def rank(k: int):
            atom = left[k]
            fresh = {t for t in atom[1:] if t.startswith("?") and t not in bound}
            linked = len(fresh) < len(atom) - 1
            return not linked, len(fresh), len(index.get(atom[0], ())), k

        atom = left.pop(min(range(len(left)), key=rank))
        fixed, new, table = _join_step(atom, bound, allowed, index)
        steps.append((fixed, new, table))
        bound.update(var for _, var in new)
    free = [v for v, _ in schema.params if v not in bound]

    def extend(i: int, binding: dict[str, str]):
        if i == len(steps):
            yield from _free(free, binding, by_type, types)
            return
        fixed, new, table = steps[i]
        for fact in table.get(tuple(binding.get(t, t) for _, t in fixed), ()):
            grown = dict(binding)
            for pos, var in new:
                grown[var] = fact[pos]
            yield from extend(i + 1, grown)

    yield from extend(0, {})


def _join_step(atom: Atom, bound: set[str], allowed: dict[str, set[str]], index: dict[str, list[Atom]]):
    """How one precondition joins after the variables in ``bound``: (the positions looked up
    by, the variables it binds, its facts grouped by the looked-up values)."""
    fixed, new, same = [], [], []  # (position, term), (position, variable), (position, earlier position)
    first: dict[str, int] = {}
    for pos, term in enumerate(atom[1:], start=1):
        if not term.startswith("?") or term in bound:
            fixed.append((pos, term))
        elif term in first:
            same.append((pos, first[term]))
        else:
            first[term] = pos
            new.append((pos, term))
    table: dict[tuple[str, ...], list[Atom]] = {}
    for fact in index.get(atom[0], ()):
        if len(fact) != len(atom):
            continue
        if all(fact[p] == fact[q] for p, q in same) and all(fact[p] in allowed[v] for p, v in new):
            table.setdefault(tuple(fact[p] for p, _ in fixed), []).append(fact)
    return fixed, new, table


def _free(free: list[str], binding: dict[str, str], by_type, types):
    if not free:
        yield binding
        return
    var = free[0]
    for obj in by_type.get(types[var], ()):
        yield from _free(free[1:], {**binding, var: obj}, by_type, types)


def _instantiate(schema: Schema, binding: dict[str, str]) -> Operator:
    def sub(atom: Atom) -> Atom:
        return (atom[0], *(binding.get(t, t) for t in atom[1:]))

    args = tuple(binding[v] for v, _ in schema.params)
    return Operator(
        text=format_action(schema.name, args),
        name=schema.name,
        args=args,
        pre=frozenset(map(sub, schema.pre)),
        add=frozenset(map(sub, schema.add)),
        delete=frozenset(map(sub, schema.delete)),
    )
