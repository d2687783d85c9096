"""AutoToS's Sokoban tests answered by qplan's world (../shared/autotos/src/sokoban when present)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from qplan.bench.replay.autotos_sokoban import (
    SokobanWorlds,
    file_positions,
    fix_sokoban,
    sokoban_problem,
)
from qplan.core.oracle import BudgetedOracle
from qplan.domains.load import load_problem
from qplan.planners.autotos_domains import sokoban_plan
from qplan.sandbox.search import state_key

SOKOBAN = Path(__file__).resolve().parents[1].parent / "shared" / "autotos" / "src" / "sokoban"


@pytest.fixture(scope="module")
def worlds(tmp_path_factory):
    if not SOKOBAN.is_dir():
        pytest.skip(f"AutoToS's Sokoban files are not at {SOKOBAN} (../shared/autotos)")
    return SokobanWorlds(SOKOBAN / "domain.pddl", tmp_path_factory.mktemp("sokoban"))


def test_a_problem_reads_as_autotos_reads_it(worlds):
    start, grid = sokoban_problem(SOKOBAN / "unittests_instances" / "p01.pddl")
    assert start == {"at-player": (4, 4), "at-stone": [(2, 2), (3, 3)]}
    assert grid[5][4] == grid[5][5] == 2 and grid[0][0] == 1 and grid[1][1] == 0


def test_every_listed_successor_is_a_true_successor_and_goals_are_goals(worlds):
    first = json.loads((SOKOBAN / "sokoban_successors.jsonl").read_text().splitlines()[0])
    state, grid = fix_sokoban(first["state"]), first["grid"]
    true = {state_key(s) for s in worlds.successors(state, grid)}
    assert {state_key(fix_sokoban(s)) for s in first["successors"]} <= true
    goal = json.loads((SOKOBAN / "sokoban_goals.jsonl").read_text().splitlines()[0])
    non_goal = json.loads((SOKOBAN / "sokoban_non_goals.jsonl").read_text().splitlines()[0])
    assert worlds.is_goal(fix_sokoban(goal["state"]), goal["grid"])
    assert not worlds.is_goal(fix_sokoban(non_goal["state"]), non_goal["grid"])
    assert worlds.wmq >= 3


def test_a_path_of_states_reads_as_a_plan_the_world_accepts(worlds):
    start, grid = sokoban_problem(SOKOBAN / "unittests_instances" / "p01.pddl")
    step = {"at-player": (4, 3), "at-stone": [(2, 2), (3, 3)]}  # the player moves up
    plan = sokoban_plan([start, step], grid)
    assert plan == ["(move player-01 pos-05-05 pos-05-04 dir-up)"]
    problem = SOKOBAN / "unittests_instances" / "p01.pddl"
    world = load_problem(problem, SOKOBAN / "domain.pddl", world="sas").world
    accepted = BudgetedOracle(world, budget=None).rollout(file_positions(problem, plan))
    assert accepted.failed_index is None and len(accepted.steps) == 1
    wall = file_positions(problem, ["(move player-01 pos-05-05 pos-04-05 dir-left)"])  # a wall
    assert BudgetedOracle(world, budget=None).rollout(wall).failed_index == 0
    assert not worlds.plan_reaches_goal(problem, plan)  # one step is not the goal
