"""AutoToS's Sokoban unit tests and evaluation for the replay, asked of qplan's world.

States are ``{'at-player': (x, y), 'at-stone': [(x, y), ...]}`` over a grid (0 free, 1 wall,
2 goal cell), with ``x`` the first number of a ``pos-x-y`` location minus one. The true answers
come from the sokoban-sequential PDDL domain AutoToS ships, grounded by Fast Downward's
translator (qplan's SAS+ world): a problem is written for each state asked about.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

from qplan.core.errors import PDDLError
from qplan.core.oracle import BudgetedOracle
from qplan.domains.load import load_problem
from qplan.planners import autotos_text as say
from qplan.planners.autotos_domains import fact_parts, sokoban_plan
from qplan.planners.autotos_loop import (
    CompletenessCase,
    EvalCase,
    GoalCase,
    Judged,
    SearchCase,
    Suite,
    checked_list,
)

_POS = re.compile(r"pos-(\d+)-(\d+)")


def sokoban_problem(path: Path) -> tuple[dict, list]:
    """AutoToS's reading of a Sokoban problem: the start (stones in file order) and the grid."""
    text = path.read_text()
    cells = _POS.findall(text)
    rows, cols = max(int(a) for a, _ in cells), max(int(b) for _, b in cells)
    grid = [[0] * cols for _ in range(rows)]
    goals = {(int(a) - 1, int(b) - 1) for a, b in re.findall(r"\(IS-GOAL pos-(\d+)-(\d+)\)", text)}
    for x, y in goals:
        grid[x][y] = 2
    free = {(int(a) - 1, int(b) - 1) for a, b in re.findall(r"\(clear pos-(\d+)-(\d+)\)", text)}
    ats = re.findall(r"\(at (.*) pos-(\d+)-(\d+)\)", text)
    free |= {(int(b) - 1, int(c) - 1) for _, b, c in ats}
    start: dict = {}
    for thing, b, c in ats:
        where = (int(b) - 1, int(c) - 1)
        if "player" in thing:
            start["at-player"] = where
        else:
            start.setdefault("at-stone", []).append(where)
    for x in range(rows):
        for y in range(cols):
            if (x, y) not in free and (x, y) not in goals:
                grid[x][y] = 1
    return start, grid


def file_positions(problem: Path, actions: list[str]) -> list[str]:
    """AutoToS writes positions with two digits (pos-05-04); some problem files do not."""
    if re.search(r"pos-0\d", problem.read_text()):
        return actions
    return [re.sub(r"pos-0*(\d+)-0*(\d+)", r"pos-\1-\2", a) for a in actions]


def fix_sokoban(state):
    if isinstance(state, dict):
        if "at-player" in state:
            state["at-player"] = tuple(state["at-player"])
        if "at-stone" in state:
            state["at-stone"] = [tuple(p) for p in state["at-stone"]]
    return state


class SokobanWorlds:
    def __init__(self, domain: Path, scratch: Path):
        self.domain = domain
        self.scratch = scratch
        self.oracles: list[BudgetedOracle] = []
        self._count = 0
        self.translator_answers = 0  # goal labels the translator's analysis gave (one WMQ each)
        self.plan_wmq: dict[str, int] = {}  # instance file name -> WMQ of its plan's check

    @property
    def wmq(self) -> int:
        return sum(o.wmq for o in self.oracles) + self.translator_answers

    def _oracle(self, state: dict, grid: list, goal: str = "stones") -> BudgetedOracle:
        """A world for ``state``; the goal is the stones' (``stones``) or the player leaving its
        cell (``leave``: any action does it, so the translator keeps every action)."""
        rows, cols = len(grid), len(grid[0])
        cells = [(x, y) for x in range(rows) for y in range(cols)]
        stones = [f"stone-{n:02}" for n in range(1, len(state["at-stone"]) + 1)]
        taken = {tuple(state["at-player"]), *map(tuple, state["at-stone"])}
        pos = lambda x, y: f"pos-{x + 1}-{y + 1}"  # noqa: E731
        facts = [f"(IS-GOAL {pos(x, y)})" if grid[x][y] == 2 else f"(IS-NONGOAL {pos(x, y)})" for x, y in cells]
        steps = {"dir-left": (-1, 0), "dir-right": (1, 0), "dir-up": (0, -1), "dir-down": (0, 1)}
        for x, y in cells:
            for name, (dx, dy) in steps.items():
                tx, ty = x + dx, y + dy
                if grid[x][y] != 1 and 0 <= tx < rows and 0 <= ty < cols and grid[tx][ty] != 1:
                    facts.append(f"(MOVE-DIR {pos(x, y)} {pos(tx, ty)} {name})")
        facts.append(f"(at player-01 {pos(*state['at-player'])})")
        for stone, (x, y) in zip(stones, state["at-stone"], strict=True):
            facts.append(f"(at {stone} {pos(x, y)})")
            if grid[x][y] == 2:
                facts.append(f"(at-goal {stone})")
        facts += [f"(clear {pos(x, y)})" for x, y in cells if grid[x][y] != 1 and (x, y) not in taken]
        objects = (["dir-down - direction", "dir-left - direction", "dir-right - direction", "dir-up - direction",
                    "player-01 - player"] + [f"{pos(x, y)} - location" for x, y in cells]
                   + [f"{s} - stone" for s in stones])
        goal = (" ".join(f"(at-goal {s})" for s in stones) if goal == "stones"
                else f"(clear {pos(*state['at-player'])})")
        self._count += 1
        path = self.scratch / f"s{self._count}.pddl"
        path.write_text(f"(define (problem q{self._count}) (:domain sokoban-sequential)\n(:objects {' '.join(objects)})"
                        f"\n(:init {' '.join(facts)})\n(:goal (and {goal})))\n")
        oracle = BudgetedOracle(load_problem(path, self.domain, world="sas").world, budget=None)
        self.oracles.append(oracle)
        return oracle

    def state_of(self, oracle: BudgetedOracle, world_state) -> dict:
        out: dict = {"at-player": None, "at-stone": []}
        for fact in oracle.view.state_facts(world_state):
            name, args = fact_parts(fact)
            if name == "at":
                x, y = (int(v) - 1 for v in _POS.match(args[1]).groups())
                if args[0].startswith("player"):
                    out["at-player"] = (x, y)
                else:
                    out["at-stone"].append((x, y))
        return out

    def successors(self, state: dict, grid: list) -> list[dict]:
        try:
            oracle = self._oracle(state, grid, goal="leave")
        except PDDLError:  # the translator found no action at all: the player cannot move
            return []
        start = oracle.initial_state
        return [self.state_of(oracle, oracle.query(start, a).next_state) for a in sorted(oracle.valid_actions(start))]

    def is_goal(self, state: dict, grid: list) -> bool:
        try:
            oracle = self._oracle(state, grid)
        except PDDLError:
            # The translator proved the goal already holds (an empty task) or cannot be reached
            # even ignoring deletes: the answer is whether every stone is on a goal cell.
            self.translator_answers += 1
            return all(grid[x][y] == 2 for x, y in state["at-stone"])
        return oracle.check_goal(oracle.initial_state)

    def plan_reaches_goal(self, problem: Path, actions: list[str]) -> bool:
        actions = file_positions(problem, actions)
        oracle = BudgetedOracle(load_problem(problem, self.domain, world="sas").world, budget=None)
        self.oracles.append(oracle)
        rollout = oracle.rollout(actions)
        reached = rollout.failed_index is None and oracle.check_goal(rollout.final_state)
        self.plan_wmq[problem.name] = self.plan_wmq.get(problem.name, 0) + oracle.wmq
        return reached




class SokobanSuite(Suite):
    """AutoToS's Sokoban tests (folders read in sorted order; AutoToS lists them unsorted)."""

    successor_prompt = say.SOKOBAN_SUCCESSOR
    goal_prompt = say.SOKOBAN_GOAL
    search_timeout_s = 600.0
    check_name = "sokoban"
    outcome_line = staticmethod(say.sokoban_outcome)

    def __init__(self, tree: Path, worlds: SokobanWorlds, instances: Path | None = None,
                 unit_order: list[str] | None = None, evaluate: bool = True):
        self.tree = tree / "sokoban"
        self.instances = instances or self.tree / "test_instances"
        self.worlds = worlds
        self.disagreements: list[str] = []
        self.unit_order = unit_order  # the soundness test's instance files by name (default: sorted)
        self.evaluate = evaluate  # False: the tests only (the replay's probes of an order)

    def unit_files(self) -> list[Path]:
        """The soundness test's instances. AutoToS takes them in its directory's listing order,
        which depends on the file system; the log only shows which one failed first."""
        files = sorted((self.tree / "unittests_instances").glob("*.pddl"))
        if self.unit_order:
            rank = {name: i for i, name in enumerate(self.unit_order)}
            files.sort(key=lambda p: rank.get(p.name, len(rank)))
        return files

    def _lines(self, name: str) -> list[dict]:
        return [json.loads(line) for line in (self.tree / name).read_text().splitlines() if line.strip()]

    def goal_cases(self):
        for name, expected in (("sokoban_goals.jsonl", True), ("sokoban_non_goals.jsonl", False)):
            for line in self._lines(name):
                state, grid = fix_sokoban(line["state"]), line["grid"]
                yield GoalCase(state=state, args=[grid], label=self._label(state, grid, expected),
                               wrap=lambda feedback, rest: say.sokoban_grid(str(rest[0])) + feedback)

    def _label(self, state, grid, expected):
        def ask() -> bool:
            truth = self.worlds.is_goal(state, grid)
            if truth != expected:
                self.disagreements.append(f"the world says goal={truth} for {state} (AutoToS: {expected})")
            return truth
        return ask

    def soundness_cases(self):
        for path in self.unit_files():
            start, grid = sokoban_problem(path)
            yield SearchCase(start=start, successor_args=[grid], goal_args=[grid],
                             wrap=lambda feedback, g=grid: say.sokoban_grid(str(g)) + feedback)

    def completeness_cases(self):
        for line in self._lines("sokoban_successors.jsonl"):
            state, grid = fix_sokoban(line["state"]), line["grid"]
            listed = [fix_sokoban(s) for s in line["successors"]]
            yield CompletenessCase(state=state, args=[grid], truth=self._truth(state, grid, listed),
                                   wrap=lambda feedback, g=grid: say.sokoban_grid(str(g)) + feedback)

    def _truth(self, state, grid, listed):
        def ask() -> list[dict]:
            world = self.worlds.successors(state, grid)
            return checked_list(state, world, listed, self.disagreements)
        return ask

    def eval_cases(self):
        if not self.evaluate:
            return
        costs = json.loads((self.tree / "sokoban_optimal_costs.json").read_text())
        for path in sorted(self.instances.glob("*.pddl")):
            start, grid = sokoban_problem(path)
            yield EvalCase(name=path.name, start=start, successor_args=[grid], goal_args=[grid],
                           optimal=costs.get(path.name))

    def judge(self, case: EvalCase, path: list | None) -> Judged:
        grid = case.successor_args[0]
        if path is None:
            return Judged(False, [f"File: {case.name}: Failed to find a goal state"])
        try:
            plan = sokoban_plan(path, grid)
            valid = self.worlds.plan_reaches_goal(self.instances / case.name, plan)
        except (KeyError, TypeError, ValueError, StopIteration, IndexError):
            plan, valid = None, False
        if not valid:
            self.disagreements.append(f"{case.name}: the world refuses the plan read from the found path")
        if case.optimal == len(path) - 1:
            return Judged(True, plan=plan)
        return Judged(False, [f"File: {case.name}: Found solution of length {len(path) - 1}, optimal: {case.optimal}",
                              f"Grid {grid}", str(path)], plan)
