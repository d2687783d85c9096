"""A PDDL problem as a world model, grounded by Fast Downward's translator.

States are tuples of variable values of the SAS+ task. Valid actions, transitions, the
goal test and the facts of a state all come from the grounded task, so anything the
translator reads (ADL conditions, conditional effects, equality, negative preconditions,
``either`` types, action costs, derived predicates) works here without code of ours.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cached_property
from pathlib import Path

from qplan.core.actions import atom_text, find_actions, format_action, pddlgym_form, split_action
from qplan.core.errors import ActionSyntaxError, InvalidAction, PDDLError
from qplan.domains.bounds import Clock
from qplan.domains.bounds import current as current_limits
from qplan.domains.generic_render import render_goal
from qplan.domains.render import Renderer, domain_description
from qplan.domains.sas.parsed import ParsedTask, condition_text, effect_text, parse_task
from qplan.domains.sas.translate import SASTask, translate, value_atom
from qplan.domains.sas.unsupported import check_supported

SASState = tuple[int, ...]
_DUMMY = ["Atom dummy(val1)", "Atom dummy(val2)"]


class _Op:
    __slots__ = ("text", "pre", "effects", "cost")

    def __init__(self, text, pre, effects, cost):
        self.text = text
        self.pre = pre
        self.effects = effects
        self.cost = cost


def _canonical(sas_name: str) -> str:
    name, *args = sas_name.split()
    return format_action(name, tuple(args))


class SASWorld:
    """A classical PDDL problem (STRIPS, ADL, action costs, axioms) as a world model."""

    backend = "sas"

    def __init__(self, parsed: ParsedTask, task: SASTask, domain_path: str, problem_path: str):
        if task.values == [_DUMMY] and not task.operators:
            raise PDDLError(f"{problem_path}: Fast Downward's translator reduced the problem to a trivial "
                            "task (its goal is unreachable even ignoring deletes, or empty), so it grounds "
                            "no actions to simulate")
        self.parsed = parsed
        self.task = task
        self.name = parsed.domain_name
        self.domain_path = domain_path
        self.problem_path = problem_path
        self.translate_s = task.translate_s
        self._domain, self._problem = parsed.shim(domain_path, problem_path)
        self._names = [[value_atom(v) for v in values] for values in task.values]
        self._derived = [v for v, layer in enumerate(task.axiom_layers) if layer >= 0]
        self._layers = sorted({task.axiom_layers[v] for v in self._derived})
        self._axioms_by_layer = {layer: [(ax.conditions, ax.var, ax.value) for ax in task.axioms
                                         if task.axiom_layers[ax.var] == layer] for layer in self._layers}
        self._default = {v: task.init[v] for v in self._derived}
        self._by_text: dict[str, list[_Op]] = {}
        # Operators indexed by one of their preconditions: a state only looks at the operators
        # whose indexed (var, value) it has.
        self._index: list[list[list[tuple[_Op, tuple]]]] = [[[] for _ in vals] for vals in task.values]
        self._free: list[_Op] = []
        for sas_op in task.operators:
            op = _Op(_canonical(sas_op.name), sas_op.pre, sas_op.effects, sas_op.cost)
            self._by_text.setdefault(op.text, []).append(op)
            if op.pre:
                (var, val), rest = op.pre[0], op.pre[1:]
                self._index[var][val].append((op, rest))
            else:
                self._free.append(op)
        self._init = self._derive(list(task.init))
        self._goal = task.goal
        self._valid_cache: dict[SASState, tuple[str, ...]] = {}
        fluent = {a for names in self._names for n in names if n is not None for a in [n[1]]}
        self._static = frozenset(parsed.init - fluent)

    @classmethod
    def from_files(cls, domain_path: str | Path, problem_path: str | Path, clock: Clock | None = None) -> SASWorld:
        clock = clock or current_limits().start()
        check_supported(domain_path, "domain")
        check_supported(problem_path, "problem")
        parsed = parse_task(domain_path, problem_path)
        clock.check(f"reading {problem_path}")
        return cls(parsed, translate(domain_path, problem_path, clock=clock), str(domain_path), str(problem_path))

    # -- WorldModel protocol ------------------------------------------------
    def initial_state(self) -> SASState:
        return self._init

    def is_goal(self, state: SASState) -> bool:
        return all(state[v] == x for v, x in self._goal)

    def valid_actions(self, state: SASState) -> Sequence[str]:
        cached = self._valid_cache.get(state)
        if cached is None:
            found = {op.text for op in self._free}
            index = self._index
            for var, val in enumerate(state):
                for op, rest in index[var][val]:
                    if op.text not in found and all(state[v] == x for v, x in rest):
                        found.add(op.text)
            cached = tuple(sorted(found))
            if len(self._valid_cache) < 100_000:
                self._valid_cache[state] = cached
        return cached

    def parse_action(self, text: str) -> str:
        name, args = split_action(text)
        schema = self.parsed.schemas.get(name)
        if schema is None:
            raise ActionSyntaxError(
                f"unknown action {name!r}; this domain has {', '.join(sorted(self.parsed.schemas))}")
        if len(args) != len(schema.params):
            raise ActionSyntaxError(f"{name} takes {len(schema.params)} arguments, got {len(args)}")
        return format_action(name, args)

    def step(self, state: SASState, action: str) -> SASState:
        ops = self._by_text.get(action)
        if ops is None:
            raise InvalidAction(self._never_reason(action))
        for op in ops:
            if all(state[v] == x for v, x in op.pre):
                return self._apply(state, op)
        # The translator splits a disjunctive precondition into several operators of one name;
        # the one closest to applicable gives the most useful reason.
        missing = min(([(v, x) for v, x in op.pre if state[v] != x] for op in ops), key=len)
        raise InvalidAction(f"{action} is not applicable: it requires "
                            f"{', '.join(self._pair_text(v, x) for v, x in missing)}")

    def state_facts(self, state: SASState) -> list[str]:
        return sorted(atom_text(a) for a in self.state_atoms(state))

    def goal_facts(self) -> list[str]:
        literals = self.parsed.goal_literals()
        if literals is None:
            return [self._pair_text(v, x) for v, x in self._goal]
        return [atom_text(a) if positive else f"not {atom_text(a)}" for positive, a in literals]

    def unmet_goals(self, state: SASState) -> list[str]:
        literals = self.parsed.goal_literals()
        if literals is None:
            return [self._pair_text(v, x) for v, x in self._goal if state[v] != x]
        atoms = self.state_atoms(state)
        return [atom_text(a) if positive else f"not {atom_text(a)}"
                for positive, a in literals if (a in atoms) != positive]

    def describe_state(self, state: SASState) -> str:
        return self._renderer.state(self.state_atoms(state))

    def describe_goal(self) -> str:
        literals = self.parsed.goal_literals()
        if literals is None:
            return f"The goal is: {condition_text(self.parsed.goal)}."
        negative = [a for positive, a in literals if not positive]
        if self._renderer.style == "generic":
            return render_goal([a for positive, a in literals if positive], self.parsed.objects, negative)
        lines = [f"{atom_text(a)} must be false." for a in negative]
        return "\n".join(part for part in (self._renderer.goal(), *lines) if part)

    def describe_domain(self, variant: str = "") -> str:
        style = self._renderer.style
        if style != "generic":
            return domain_description(style, self._domain, variant)
        return generic_description(self.parsed)

    @property
    def style(self) -> str:
        return self._renderer.style

    def objects(self) -> list[str]:
        return sorted(self.parsed.objects)

    def action_names(self) -> list[str]:
        return sorted(self.parsed.schemas)

    def find_actions(self, text: str) -> list[str]:
        """Actions written in a piece of a model's answer, as written (the oracle canonicalises)."""
        return find_actions(text, self.action_names())

    def paper_action_form(self, action: str) -> str:
        return pddlgym_form(action, self.parsed.objects, bool(self.parsed.types))

    # -- costs -------------------------------------------------------------------
    def action_cost(self, action: str) -> int:
        """The action's cost: its ``total-cost`` increase when the problem has that metric, else 1."""
        if not self.task.metric:
            return 1
        ops = self._by_text.get(action)
        return ops[0].cost if ops else 1

    def plan_cost(self, actions: Sequence[str]) -> int:
        return sum(self.action_cost(a) for a in actions)

    # -- helpers ---------------------------------------------------------------
    def state_atoms(self, state: SASState) -> frozenset:
        """True atoms of a state: its fluent facts, static facts, and derived facts of the domain."""
        atoms = set(self._static)
        for var, val in enumerate(state):
            name = self._names[var][val]
            if name is not None and name[0] and not name[1][0].startswith("new-axiom@"):
                atoms.add(name[1])
        return frozenset(atoms)

    def _apply(self, state: SASState, op: _Op) -> SASState:
        new = list(state)
        for var, val, conds in op.effects:
            if not conds or all(state[v] == x for v, x in conds):
                new[var] = val
        return self._derive(new) if self._derived else tuple(new)

    def _derive(self, values: list[int]) -> SASState:
        """Derived variables from their axioms: layer by layer, each to its fixpoint."""
        for var, default in self._default.items():
            values[var] = default
        for layer in self._layers:
            rules = self._axioms_by_layer[layer]
            changed = True
            while changed:
                changed = False
                for conds, var, val in rules:
                    if values[var] != val and all(values[v] == x for v, x in conds):
                        values[var] = val
                        changed = True
        return tuple(values)

    def _pair_text(self, var: int, val: int) -> str:
        name = self._names[var][val]
        if name is None:  # "<none of those>": none of the variable's atoms holds
            others = [atom_text(n[1]) for n in self._names[var] if n is not None and n[0]]
            return "none of " + ", ".join(others)
        positive, atom = name
        if atom[0].startswith("new-axiom@"):
            return "a compound condition of the action"
        return atom_text(atom) if positive else f"not {atom_text(atom)}"

    def _never_reason(self, action: str) -> str:
        name, args = split_action(action)
        unknown = [a for a in args if a not in self.parsed.objects]
        if unknown:
            return f"{action} names unknown object {unknown[0]}"
        schema = self.parsed.schemas.get(name)
        if schema is not None:
            for (var, typ), arg in zip(schema.params, args, strict=False):
                if not _fits(self.parsed, arg, typ):
                    return (f"{action} can never be executed: {arg} is a {self.parsed.objects[arg]}, "
                            f"and {var.lstrip('?')} must be a {typ}")
        return f"{action} can never be executed in this problem (a precondition that never changes is false)"

    @cached_property
    def _renderer(self) -> Renderer:
        return Renderer(self._domain, self._problem)


def _fits(parsed: ParsedTask, obj: str, typ: str) -> bool:
    if not isinstance(typ, str):  # (either a b)
        return True
    return parsed.is_subtype(parsed.objects.get(obj, "object"), typ)


def generic_description(parsed: ParsedTask) -> str:
    """How a domain without a shipped description works, from its action schemas."""
    lines = [f"PDDL domain {parsed.domain_name}. The task is to reach a state where every goal fact holds.",
             "", "Actions (write them exactly in this form, with object names for the parameters):"]
    for schema in sorted(parsed.schemas.values(), key=lambda s: s.name):
        params = ",".join(v.lstrip("?") for v, _ in schema.params)
        kinds = ", ".join(f"{v.lstrip('?')} is a {t}" for v, t in schema.params if t != "object")
        lines.append(f"- {schema.name}({params})" + (f" where {kinds}" if kinds else ""))
        lines.append(f"  requires: {condition_text(schema.precondition)}")
        effects = "; ".join(effect_text(e) for e in schema.effects) or "nothing"
        lines.append(f"  effects: {effects}")
    return "\n".join(lines)
