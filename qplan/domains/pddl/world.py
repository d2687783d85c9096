"""The PDDL world model: valid actions from our grounding, transitions through pddlgym.

pddlgym is imported only when the first transition is asked for, so reading and
describing problems stays light. States are frozensets of atom tuples.
"""

from __future__ import annotations

import contextlib
import functools
import importlib.util
import io
import sys
import threading
import warnings
from collections.abc import Sequence
from functools import cached_property
from pathlib import Path

from qplan.core.actions import atom_text, find_actions, format_action, pddlgym_form, split_action
from qplan.core.errors import ActionSyntaxError, InvalidAction, PDDLError
from qplan.domains.bounds import Clock
from qplan.domains.pddl.task import (
    Atom,
    Domain,
    Operator,
    Problem,
    ground,
    load_domain,
    load_problem,
)
from qplan.domains.render import Renderer, domain_description

PDDLState = frozenset[Atom]


_import_lock = threading.RLock()  # reentrant: the rest of pddlgym's package may load under it


def _package_without_init(name: str) -> None:
    """Put package ``name`` in ``sys.modules`` without running its ``__init__`` yet: its
    submodules import as usual, and the first other attribute asked of the package runs the
    ``__init__`` then.

    pddlgym's ``__init__`` registers its gym environments and imports its renderers (matplotlib,
    scipy, scikit-image, networkx): about a second of CPU in every process, for nothing qplan
    uses (the transitions are ``pddlgym.core``'s, the parsers ``pddlgym.parser``'s).
    """
    if name in sys.modules:
        return
    spec = importlib.util.find_spec(name)
    if spec is None or spec.loader is None or spec.submodule_search_locations is None:
        return  # not an ordinary package: imported the usual way
    module = importlib.util.module_from_spec(spec)

    def rest_of_package(attribute: str):
        with _import_lock:
            if "__getattr__" in module.__dict__:
                del module.__dict__["__getattr__"]
                spec.loader.exec_module(module)
        try:
            return module.__dict__[attribute]
        except KeyError:
            raise AttributeError(f"module {name!r} has no attribute {attribute!r}") from None

    module.__getattr__ = rest_of_package  # type: ignore[attr-defined]
    sys.modules[name] = module


def import_pddlgym():
    """Import pddlgym quietly: gym prints a deprecation banner to stderr on import.

    The banner is silenced only when importing from the main thread: swapping
    ``sys.stderr`` is process-wide, and another thread's output must not vanish with it.
    The bench imports pddlgym in its main thread before starting workers.
    """
    with _import_lock:
        quiet = threading.current_thread() is threading.main_thread() and "pddlgym.core" not in sys.modules
        with warnings.catch_warnings(), (contextlib.redirect_stderr(io.StringIO()) if quiet
                                         else contextlib.nullcontext()):
            warnings.simplefilter("ignore")
            _package_without_init("pddlgym")
            import pddlgym.core
            import pddlgym.parser
            import pddlgym.structs
    return pddlgym


class PDDLWorld:
    """A STRIPS(+typing) problem as a world model."""

    backend = "pddlgym"

    def __init__(self, domain: Domain, problem: Problem, clock: Clock | None = None):
        self.domain = domain
        self.problem = problem
        self.name = domain.name
        self.operators: list[Operator] = ground(domain, problem, clock)
        self._by_text = {op.text: op for op in self.operators}
        self._schemas = {name: len(s.params) for name, s in domain.schemas.items()}
        self._goal = frozenset(problem.goal)
        self._init = frozenset(problem.init)
        self._valid_cache: dict[PDDLState, tuple[str, ...]] = {}
        # pddlgym's successors, kept: plans are played again from the start (a plan check
        # after the run, each round of a feedback loop), and pddlgym is deterministic
        self._next_cache: dict[tuple[PDDLState, str], PDDLState] = {}

    @classmethod
    def from_files(cls, domain_path: str | Path, problem_path: str | Path, clock: Clock | None = None) -> PDDLWorld:
        domain = load_domain(domain_path)
        return cls(domain, load_problem(problem_path, domain), clock)

    # -- WorldModel protocol ------------------------------------------------
    def initial_state(self) -> PDDLState:
        return self._init

    def is_goal(self, state: PDDLState) -> bool:
        return self._goal <= state

    def goal_facts(self) -> list[str]:
        return [atom_text(a) for a in self.problem.goal]

    def unmet_goals(self, state: PDDLState) -> list[str]:
        return [atom_text(a) for a in self.problem.goal if a not in state]

    def valid_actions(self, state: PDDLState) -> Sequence[str]:
        cached = self._valid_cache.get(state)
        if cached is None:
            cached = tuple(op.text for op in self.operators if op.pre <= state)
            if len(self._valid_cache) < 100_000:
                self._valid_cache[state] = cached
        return cached

    def parse_action(self, text: str) -> str:
        name, args = split_action(text)
        if name not in self._schemas:
            raise ActionSyntaxError(
                f"unknown action {name!r}; this domain has {', '.join(sorted(self._schemas))}"
            )
        if len(args) != self._schemas[name]:
            raise ActionSyntaxError(f"{name} takes {self._schemas[name]} arguments, got {len(args)}")
        return format_action(name, args)

    def step(self, state: PDDLState, action: str) -> PDDLState:
        op = self._by_text.get(action)
        if op is None:
            name, args = split_action(action)
            unknown = [a for a in args if a not in self._objects]
            if unknown:
                raise InvalidAction(f"{action} names unknown object {unknown[0]}")
            raise InvalidAction(f"{action} can never be executed in this problem (wrong object types)")
        missing = sorted(op.pre - state)
        if missing:
            raise InvalidAction(
                f"{action} is not applicable: it requires {', '.join(atom_text(a) for a in missing)}"
            )
        if not isinstance(state, frozenset):  # only the world's own states are kept
            return self._pddlgym_step(state, op)
        after = self._next_cache.get((state, action))
        if after is None:
            after = self._pddlgym_step(state, op)
            if len(self._next_cache) < 10_000:  # a bound on memory for long searches
                self._next_cache[(state, action)] = after
        return after

    def state_facts(self, state: PDDLState) -> list[str]:
        return sorted(atom_text(a) for a in state)

    def describe_state(self, state: PDDLState) -> str:
        return self._renderer.state(state)

    def describe_goal(self) -> str:
        return self._renderer.goal()

    def describe_domain(self, variant: str = "") -> str:
        """What the domain is and how its actions are written, for a model's prompt.

        ``variant="p"`` asks for the paper's reworded action descriptions where a domain has them.
        """
        return domain_description(self._renderer.style, self.domain, variant)

    def action_names(self) -> list[str]:
        return sorted(self._schemas)

    def objects(self) -> list[str]:
        return sorted(self._objects)

    @property
    def style(self) -> str:
        return self._renderer.style

    def find_actions(self, text: str) -> list[str]:
        """Actions written in a piece of a model's answer, as written (the oracle canonicalises)."""
        return find_actions(text, self.action_names())

    def paper_action_form(self, action: str) -> str:
        return pddlgym_form(action, self._objects, self.domain.typed)

    # -- helpers ---------------------------------------------------------------
    @cached_property
    def _renderer(self) -> Renderer:
        return Renderer(self.domain, self.problem)

    @cached_property
    def _objects(self) -> dict[str, str]:
        return {**self.domain.constants, **self.problem.objects}

    def check_pddlgym(self) -> None:
        """Raise PDDLError now, not at the first transition, when pddlgym cannot read the files."""
        self._gym  # noqa: B018 (reading it parses the files)

    @cached_property
    def _gym(self):
        pddlgym = import_pddlgym()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                dom = _gym_domain(pddlgym, self.domain.path)
                prob = pddlgym.parser.PDDLProblemParser(
                    self.problem.path, dom.domain_name, dom.types, dom.predicates, dom.actions, dom.constants
                )
        except Exception as exc:  # pddlgym raises bare assertions and regex errors
            raise PDDLError(f"pddlgym cannot read {self.problem.path}: {exc or type(exc).__name__}") from exc
        entities = {o.name: o for o in prob.objects}
        return _GymBridge(pddlgym, dom, prob, entities)

    def _pddlgym_step(self, state: PDDLState, op: Operator) -> PDDLState:
        bridge = self._gym
        try:
            after = bridge.core.get_successor_state(
                bridge.to_state(state), bridge.action(op), bridge.domain, raise_error_on_invalid_action=True
            )
        except bridge.core.InvalidAction as exc:
            raise InvalidAction(f"{op.text} is not applicable in this state") from exc
        return bridge.from_state(after)


def _gym_domain(pddlgym, path: str):
    """pddlgym's parse of a domain file, shared by the problems of that domain (pddlgym reads it
    only when parsing a problem or computing a successor)."""
    return _gym_domain_of(pddlgym, path, Path(path).read_text(encoding="utf-8", errors="replace"))


@functools.lru_cache(maxsize=32)
def _gym_domain_of(pddlgym, path: str, text: str):
    return pddlgym.parser.PDDLDomainParser(path, expect_action_preds=False, operators_as_actions=True)


class _GymBridge:
    """Converts between our atom tuples and pddlgym's literals, caching both directions."""

    def __init__(self, pddlgym, domain, problem, entities):
        self.core = pddlgym.core
        self.structs = pddlgym.structs
        self.domain = domain
        self.problem = problem
        self.entities = entities
        self.objects = frozenset(problem.objects)
        self._to: dict[Atom, object] = {}
        self._from: dict[object, Atom] = {}
        self._actions: dict[str, object] = {}

    def literal(self, atom: Atom):
        lit = self._to.get(atom)
        if lit is None:
            lit = self.domain.predicates[atom[0]](*(self.entities[a] for a in atom[1:]))
            self._to[atom] = lit
            self._from[lit] = atom
        return lit

    def to_state(self, state: PDDLState):
        return self.structs.State(frozenset(map(self.literal, state)), self.objects, self.problem.goal)

    def from_state(self, gym_state) -> PDDLState:
        atoms = []
        for lit in gym_state.literals:
            atom = self._from.get(lit)
            if atom is None:
                atom = (lit.predicate.name, *(v.name for v in lit.variables))
                self._from[lit] = atom
            atoms.append(atom)
        return frozenset(atoms)

    def action(self, op: Operator):
        lit = self._actions.get(op.text)
        if lit is None:
            lit = self.domain.predicates[op.name](*(self.entities[a] for a in op.args))
            self._actions[op.text] = lit
        return lit
