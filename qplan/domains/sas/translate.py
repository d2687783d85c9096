"""Grounding a PDDL problem with Fast Downward's translator and reading its SAS+ output.

The translator runs as ``python -m fast_downward.translate`` in a child process: it prints
progress on stdout and keeps its options in a module-level global, so running it in our
process would garble a bench's output and share state between threads.

Options (each one is needed for the applicable-action set to be PDDL's, not a planner's
reduced view of it):

``--keep-unimportant-variables``
    otherwise variables that cannot influence the goal are dropped, and with them the
    preconditions that mention them: actions would look applicable where PDDL refuses them.
``--keep-no-ops``
    otherwise actions whose effects change nothing (``drive-truck t0 l0 l0``) disappear,
    although PDDL allows them.
``--keep-unreachable-facts``
    otherwise values the translator proves unreachable are removed; that does not change
    which actions apply in reachable states, but it can turn a problem whose goal is
    unreachable into an empty task, and keeps every fact available for rendering.
"""

from __future__ import annotations

import re
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from qplan.core.errors import PDDLError, PlannerFailure
from qplan.domains.bounds import MEMORY_ENV, Clock, LoadLimitError
from qplan.domains.bounds import current as current_limits

TIMEOUT_S = 300.0  # per problem; large IPC problems take minutes to ground
KEEP_OPTIONS = ("--keep-unimportant-variables", "--keep-no-ops", "--keep-unreachable-facts")
_INPUT_ERROR = 31  # the translator's exit code for a file it cannot parse
_OUT_OF_MEMORY = 20  # ... and for running out of memory
# The translator run in a child whose address space is capped first (argv[1], in bytes), so a
# huge grounding ends with a MemoryError there instead of exhausting the machine. The cap is
# set inside the child rather than with preexec_fn, which is unsafe in a threaded bench.
_RUN_CAPPED = (
    "import resource, runpy, sys\n"
    "limit = int(sys.argv[1])\n"
    "soft, hard = resource.getrlimit(resource.RLIMIT_AS)\n"
    "if hard == resource.RLIM_INFINITY or hard > limit:\n"
    "    resource.setrlimit(resource.RLIMIT_AS, (limit, hard))\n"
    "sys.argv = ['fast_downward.translate', *sys.argv[2:]]\n"
    "runpy.run_module('fast_downward.translate', run_name='__main__', alter_sys=True)\n"
)


@dataclass(frozen=True)
class SASOperator:
    name: str  # as the translator writes it: "fly plane1 city0 city1"
    pre: tuple[tuple[int, int], ...]  # (var, value) pairs that must hold
    effects: tuple[tuple[int, int, tuple[tuple[int, int], ...]], ...]  # (var, new value, conditions)
    cost: int


@dataclass(frozen=True)
class SASAxiom:
    conditions: tuple[tuple[int, int], ...]
    var: int
    value: int


@dataclass
class SASTask:
    """The grounded task: finite-domain variables, operators, axioms, initial state, goal."""

    values: list[list[str]]  # value names of each variable: "Atom at(t0, l0)", "<none of those>"
    axiom_layers: list[int]  # -1 for a state variable, the layer for a derived one
    init: tuple[int, ...]
    goal: tuple[tuple[int, int], ...]
    operators: list[SASOperator]
    axioms: list[SASAxiom] = field(default_factory=list)
    metric: bool = False  # true when the problem minimises total-cost (action costs count)
    translate_s: float = 0.0


def translate(domain: str | Path, problem: str | Path, timeout_s: float | None = None,
              clock: Clock | None = None) -> SASTask:
    """Ground ``problem`` with Fast Downward's translator; raises PDDLError when it cannot read it,
    LoadLimitError when it passes the deadline or the memory cap of ``clock``."""
    clock = clock or current_limits().start()
    timeout_s = TIMEOUT_S if timeout_s is None else timeout_s
    left = clock.left_s()
    by_deadline = left is not None and left < timeout_s
    if by_deadline:
        timeout_s = max(0.1, left)
    memory = clock.memory_mb * 2**20
    with tempfile.TemporaryDirectory(prefix="qplan-sas-") as work:
        sas_file = Path(work) / "output.sas"
        cmd = [sys.executable, "-c", _RUN_CAPPED, str(memory), str(Path(domain).resolve()),
               str(Path(problem).resolve()), "--sas-file", str(sas_file), *KEEP_OPTIONS]
        started = time.perf_counter()
        try:
            proc = subprocess.run(cmd, cwd=work, capture_output=True, text=True, timeout=timeout_s)
        except subprocess.TimeoutExpired as exc:
            if by_deadline:
                raise LoadLimitError(f"grounding {problem} (Fast Downward's translator) stopped at the "
                                     f"--deadline of {clock.deadline_s:g} s; the problem is too big to "
                                     "ground in that time") from exc
            raise PlannerFailure(f"Fast Downward's translator ran past {timeout_s:.0f} s on {problem}") from exc
        elapsed = time.perf_counter() - started
        if proc.returncode == _OUT_OF_MEMORY or (proc.returncode != 0 and "MemoryError" in proc.stderr + proc.stdout):
            raise LoadLimitError(f"grounding {problem} (Fast Downward's translator) stopped at the memory "
                                 f"limit of {clock.memory_mb} MB; the problem is too big to ground "
                                 f"(set {MEMORY_ENV} to allow more)")
        if proc.returncode != 0 or not sas_file.is_file():
            raise PDDLError(f"Fast Downward's translator cannot ground {problem}: {_reason(proc)}")
        clock.check(f"grounding {problem}")
        try:
            task = read_sas(sas_file.read_text())
        except MemoryError:
            raise LoadLimitError(f"grounding {problem}: its SAS+ task does not fit in memory") from None
    task.translate_s = elapsed
    return task


def _reason(proc: subprocess.CompletedProcess) -> str:
    lines = [ln.strip() for ln in (proc.stdout + "\n" + proc.stderr).splitlines() if ln.strip()]
    if proc.returncode == _INPUT_ERROR:
        # Its parse errors end with the most precise line ("Reason: ...").
        useful = [ln for ln in lines if not ln.startswith(("Parsing", "Normalizing", "Instantiating"))]
        return " ".join(useful[-2:]) if useful else "input error"
    errors = [ln for ln in lines if "Error" in ln or "error" in ln]
    return (errors[-1] if errors else lines[-1] if lines else f"exit code {proc.returncode}")


class _Lines:
    def __init__(self, text: str):
        self._lines = text.splitlines()
        self._i = 0

    def next(self) -> str:
        line = self._lines[self._i]
        self._i += 1
        return line

    def ints(self) -> list[int]:
        return [int(x) for x in self.next().split()]

    def int(self) -> int:
        return int(self.next())

    def expect(self, word: str) -> None:
        line = self.next()
        if line != word:
            raise PlannerFailure(f"unexpected SAS output: {line!r} where {word!r} belongs")


def read_sas(text: str) -> SASTask:
    """Read the translator's output format (version 3)."""
    r = _Lines(text)
    r.expect("begin_version")
    if r.int() != 3:
        raise PlannerFailure("the translator wrote an unknown SAS version")
    r.expect("end_version")
    r.expect("begin_metric")
    metric = r.int() == 1
    r.expect("end_metric")
    values: list[list[str]] = []
    layers: list[int] = []
    for _ in range(r.int()):
        r.expect("begin_variable")
        r.next()  # the variable's name (var0, ...)
        layers.append(r.int())
        values.append([r.next() for _ in range(r.int())])
        r.expect("end_variable")
    for _ in range(r.int()):  # mutex groups: not needed to simulate
        r.expect("begin_mutex_group")
        for _ in range(r.int()):
            r.next()
        r.expect("end_mutex_group")
    r.expect("begin_state")
    init = tuple(r.int() for _ in values)
    r.expect("end_state")
    r.expect("begin_goal")
    goal = tuple(tuple(r.ints()) for _ in range(r.int()))
    r.expect("end_goal")
    operators = []
    for _ in range(r.int()):
        r.expect("begin_operator")
        name = r.next().strip()
        pre = [tuple(r.ints()) for _ in range(r.int())]
        effects = []
        for _ in range(r.int()):
            nums = r.ints()
            count = nums[0]
            conds = tuple((nums[1 + 2 * i], nums[2 + 2 * i]) for i in range(count))
            var, old, new = nums[1 + 2 * count:]
            if old != -1:
                pre.append((var, old))
            effects.append((var, new, conds))
        cost = r.int()
        r.expect("end_operator")
        operators.append(SASOperator(name, tuple(sorted(set(pre))), tuple(effects), cost))
    axioms = []
    for _ in range(r.int()):
        r.expect("begin_rule")
        conds = tuple(tuple(r.ints()) for _ in range(r.int()))
        var, _old, new = r.ints()
        r.expect("end_rule")
        axioms.append(SASAxiom(conds, var, new))
    return SASTask(values, layers, init, goal, operators, axioms, metric)


_VALUE = re.compile(r"^(Atom|NegatedAtom) ([^(]+)\((.*)\)$")


def value_atom(name: str) -> tuple[bool, tuple[str, ...]] | None:
    """``"Atom at(t0, l0)"`` -> (True, ("at", "t0", "l0")); ``"<none of those>"`` -> None."""
    match = _VALUE.match(name)
    if not match:
        return None
    args = tuple(a.strip() for a in match.group(3).split(",") if a.strip())
    return match.group(1) == "Atom", (match.group(2), *args)
