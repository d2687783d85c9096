"""Successor generation of qplan's world models beside other planning libraries, on the same
problems and the same states.

For each problem a seeded random walk through qplan's SAS+ world gives a list of distinct
states; every world replays the walk's actions to reach the same states in its own form and is
then timed generating all successors of each (its applicable actions, each applied), the
fastest of five passes. The
figure is successors per second, over all problems of a group, and its ratio to qplan's SAS+
world on the problems both load:

- qplan's SAS+ world (qplan/domains/sas, Fast Downward's grounding, pure Python) and pddlgym
  world (our grounding, pddlgym's transitions);
- pyperplan 2.1's grounded task (``Task.get_successor_states``, pure Python);
- Mimir (pymimir 0.13, C++ behind a Python API), grounded and lifted successor generators
  through its Python API, and the grounded one called without the API's per-action wrappers;
- Fast Downward's own rate: generated states per second of its blind A* search (from its log;
  the search's hashing and open list are counted too), on the same files.

Groups: the shipped Blocksworld, Logistics and Gripper problems, and the IPC sample in
tests/data/ipc. A world that cannot read a problem is listed with its one-line reason.

    python benchmarks/world_peers.py [--smoke]
"""

from __future__ import annotations

import contextlib
import os
import random
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common import ROOT, options, record, size

from qplan.core.actions import split_action
from qplan.domains.pddl.world import PDDLWorld
from qplan.domains.sas.world import SASWorld

CANDIDATE = 3.0  # a peer this many times faster than the SAS+ world is named as a candidate backend


def groups() -> dict[str, list[tuple[Path, Path]]]:
    shipped = [(ROOT / "domains" / d / "domain.pddl", ROOT / "domains" / d / "problems" / f"p{i:03d}.pddl")
               for d in size(("blocksworld", "logistics", "gripper"), ("blocksworld", "gripper"))
               for i in size((10, 40, 70, 100), (10,))]
    ipc = []
    for folder in sorted((ROOT / "tests" / "data" / "ipc").iterdir()):
        if folder.is_dir():
            problem = next(p for p in sorted(folder.glob("*.pddl")) if "domain" not in p.name)
            ipc.append((folder / "domain.pddl", problem))
    return {"shipped": shipped, "ipc": size(ipc, [p for p in ipc if p[0].parent.name in ("depot", "satellite")])}


def key(name: str, args) -> tuple[str, ...]:
    return (name.lower(), *(a.lower() for a in args))


def paren_key(text: str) -> tuple[str, ...]:
    """``(pick-up a)`` as written by pyperplan and Mimir."""
    return key(*_split_paren(text))


def _split_paren(text: str):
    name, *args = text.strip().strip("()").split()
    return name, args


@contextlib.contextmanager
def quiet_stdout():
    """Mimir's grounder prints to the C-level stdout; the figures are ours to print."""
    sys.stdout.flush()
    saved = os.dup(1)
    with open(os.devnull, "w") as null:
        os.dup2(null.fileno(), 1)
        try:
            yield
        finally:
            sys.stdout.flush()
            os.dup2(saved, 1)
            os.close(saved)


class QplanWorld:
    def __init__(self, world):
        self.world = world

    def initial(self):
        return self.world.initial_state()

    def step(self, state, action: tuple[str, ...]):
        return self.world.step(state, f"{action[0]}({','.join(action[1:])})")

    def start_timing(self):
        # Both worlds remember each state's valid actions; the timed states must be computed afresh.
        self.world._valid_cache.clear()

    def expand(self, state) -> int:
        actions = self.world.valid_actions(state)
        for action in actions:
            self.world.step(state, action)
        return len(actions)


class Pyperplan:
    def __init__(self, domain: Path, problem: Path):
        from pyperplan import grounding
        from pyperplan.pddl.parser import Parser

        parser = Parser(str(domain), str(problem))
        parsed = parser.parse_problem(parser.parse_domain())
        self.task = grounding.ground(parsed, remove_irrelevant_operators=False)
        self.ops = {paren_key(op.name): op for op in self.task.operators}

    def initial(self):
        return self.task.initial_state

    def step(self, state, action):
        op = self.ops[action]
        if not op.applicable(state):
            raise ValueError(f"{op.name} not applicable")
        return op.apply(state)

    def start_timing(self):
        pass

    def expand(self, state) -> int:
        return len(self.task.get_successor_states(state))


class Mimir:
    def __init__(self, domain: Path, problem: Path, mode: str):
        import pymimir

        with quiet_stdout():
            self.problem = pymimir.Problem(pymimir.Domain(str(domain)), str(problem), mode=mode)

    def initial(self):
        return self.problem.get_initial_state()

    def step(self, state, action):
        for candidate in state.generate_applicable_actions(cache_result=False):
            if paren_key(str(candidate)) == action:
                return candidate.apply(state)
        raise ValueError(f"{action} not applicable")

    def start_timing(self):
        pass

    def expand(self, state) -> int:
        actions = state.generate_applicable_actions(cache_result=False)
        for action in actions:
            action.apply(state)
        return len(actions)


class MimirCore(Mimir):
    """Mimir's generator and state repository called directly (the objects its Python wrapper
    calls), without wrapping each action and state in Python: nearer the C++ rate."""

    def start_timing(self):
        context = self.problem._search_context
        self.generator = context.get_applicable_action_generator()
        self.repository = context.get_state_repository()

    def expand(self, state) -> int:
        native, count = state._advanced_state, 0
        for action in self.generator.generate_applicable_actions(native):
            self.repository.get_or_create_successor_state(native, action, 0.0)
            count += 1
        return count


def walk(sas: SASWorld, seed: int, steps: int) -> list[tuple[str, ...]]:
    """Actions of a seeded random walk through the SAS+ world (it stops early at a dead end)."""
    rng = random.Random(seed)
    state, actions = sas.initial_state(), []
    for _ in range(steps):
        valid = sas.valid_actions(state)
        if not valid:
            break
        action = rng.choice(sorted(valid))
        actions.append(key(*split_action(action)))
        state = sas.step(state, action)
    return actions


def states_along(world, actions, limit: int) -> list:
    """The distinct states the walk passes through (the initial one first), at most ``limit``."""
    state, seen = world.initial(), {}
    seen[state] = None
    for action in actions:
        if len(seen) >= limit:
            break
        state = world.step(state, action)
        seen.setdefault(state, None)
    return list(seen)[:limit]


def timed_expansions(world, states, repeats: int) -> tuple[int, float]:
    """Successors of all the states, and the least time of ``repeats`` passes: on a shared
    machine the fastest pass is the one least disturbed by other processes."""
    best = float("inf")
    for _ in range(repeats):
        world.start_timing()
        started = time.perf_counter()
        count = sum(world.expand(s) for s in states)
        best = min(best, time.perf_counter() - started)
    return count, best


def fd_rate(domain: Path, problem: Path, limit_s: int, repeats: int) -> tuple[int, float]:
    """(states generated, seconds) of Fast Downward's blind A* on the problem, from its log
    (the search's own total time, not the translator's); the fastest of ``repeats`` runs."""
    runs = [_fd_once(domain, problem, limit_s) for _ in range(repeats)]
    return max(runs, key=lambda run: run[0] / max(run[1], 1e-9))


def _fd_once(domain: Path, problem: Path, limit_s: int) -> tuple[int, float]:
    from qplan.core.fastdownward import driver_path

    with tempfile.TemporaryDirectory(prefix="qplan-fd-rate-") as work:
        done = subprocess.run([sys.executable, str(driver_path()), "--search-time-limit", f"{limit_s}s",
                               str(domain), str(problem), "--search", "astar(blind())"],
                              cwd=work, capture_output=True, text=True, timeout=limit_s + 120)
    generated = re.findall(r"Generated (\d+) state", done.stdout)
    total = re.findall(r"Total time: ([\d.]+)s", done.stdout)
    if generated and total:
        return int(generated[-1]), float(total[-1])
    # Stopped at the time limit, it prints no statistics: its last progress line gives the states
    # evaluated by then (fewer than generated, so this understates its rate).
    progress = re.findall(r"\[t=([\d.]+)s[^\]]*\] f = \d+, (\d+) evaluated", done.stdout)
    if not progress:
        raise RuntimeError(f"no search statistics in Fast Downward's log (exit {done.returncode})")
    return int(progress[-1][1]), float(progress[-1][0])


PEERS = {
    "pddlgym": lambda d, p: QplanWorld(PDDLWorld.from_files(d, p)),
    "pyperplan": lambda d, p: Pyperplan(d, p),
    "mimir_grounded": lambda d, p: Mimir(d, p, "grounded"),
    "mimir_lifted": lambda d, p: Mimir(d, p, "lifted"),
    "mimir_grounded_core": lambda d, p: MimirCore(d, p, "grounded"),
}
LABELS = {"sas": "qplan SAS+ world", "pddlgym": "qplan pddlgym world", "pyperplan": "pyperplan 2.1",
          "mimir_grounded": "Mimir grounded", "mimir_lifted": "Mimir lifted",
          "mimir_grounded_core": "Mimir grounded, native objects only",
          "fast_downward": "Fast Downward blind A* (generated states)"}


def one_problem(domain: Path, problem: Path, seed: int, steps: int, states: int, fd_limit: int,
                repeats: int) -> dict:
    """{world: (successors, seconds) or an error message} on one problem."""
    out: dict[str, object] = {}
    sas = SASWorld.from_files(domain, problem)
    actions = walk(sas, seed, steps)
    sas_states = states_along(QplanWorld(sas), actions, states)
    out["sas"] = timed_expansions(QplanWorld(sas), sas_states, repeats)
    for name, make in PEERS.items():
        try:
            world = make(domain, problem)
            # The pddlgym world makes a few thousand transitions a second: it is given fewer states.
            reached = states_along(world, actions, states if name != "pddlgym" else max(5, states // 10))
            out[name] = timed_expansions(world, reached, repeats if name != "pddlgym" else 1)
        except Exception as exc:  # each library refuses what it cannot read in its own way
            out[name] = f"{type(exc).__name__}: {str(exc).splitlines()[0][:120] if str(exc) else ''}"
    try:
        out["fast_downward"] = fd_rate(domain, problem, fd_limit, max(1, repeats // 2))
    except (RuntimeError, subprocess.TimeoutExpired) as exc:
        out["fast_downward"] = str(exc)
    return out


def main() -> None:
    options(__doc__)
    steps, states, fd_limit, repeats = size(400, 40), size(200, 20), size(10, 2), size(5, 1)
    for group, problems in groups().items():
        results = []
        for seed, (domain, problem) in enumerate(problems):
            label = f"{domain.parent.name}/{problem.name}"
            try:
                got = one_problem(domain, problem, seed, steps, states, fd_limit, repeats)
            except Exception as exc:
                print(f"  {label}: the SAS+ world cannot load it ({type(exc).__name__}: {exc}); left out")
                continue
            results.append(got)
            cells = []
            for name, value in got.items():
                cells.append(f"{name} {value[0] / value[1]:,.0f}/s" if isinstance(value, tuple) and value[1] > 0
                             else f"{name} -" if isinstance(value, tuple) else f"{name} refused")
            print(f"  {label}: " + ", ".join(cells))
            for name, value in got.items():
                if isinstance(value, str):
                    print(f"      {name}: {value}")
        summarise(group, results, len(problems))


def summarise(group: str, results: list[dict], total: int) -> None:
    def rate(name, rows):
        count = sum(r[name][0] for r in rows)
        seconds = sum(r[name][1] for r in rows)
        return count / seconds if seconds > 0 else None

    sas_rate = rate("sas", results)
    if sas_rate is None:
        return
    record(f"world.{group}.sas.successors_per_s", sas_rate, "/s", note=f"{len(results)} of {total} problems")
    for name in (*PEERS, "fast_downward"):
        rows = [r for r in results if isinstance(r[name], tuple)]
        peer, base = rate(name, rows), rate("sas", rows)
        if not rows or peer is None or not base:
            print(f"  {LABELS[name]}: no problem of the {group} group measured")
            continue
        figure = record(f"world.{group}.{name}.successors_per_s", peer, "/s", compared_with=LABELS["sas"],
                        baseline=base, note=f"{LABELS[name]}, {len(rows)} of {total} problems")
        if figure["ratio"] and figure["ratio"] >= CANDIDATE and name != "fast_downward":
            print(f"  note: {LABELS[name]} generates successors {figure['ratio']:.1f}x as fast as the SAS+ world "
                  f"on the {group} problems: a candidate backend")


if __name__ == "__main__":
    main()
