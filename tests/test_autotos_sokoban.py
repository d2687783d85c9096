"""AutoToS's Sokoban tests answered by qplan's world (../shared/autotos/src/sokoban when present)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from qplan.bench.replay.autotos import Log, _replay_once, read_log, replay_log
from qplan.bench.replay.autotos_sokoban import (
    SokobanWorlds,
    file_positions,
    fix_sokoban,
    sokoban_problem,
)
from qplan.core.oracle import BudgetedOracle
from qplan.domains.load import load_problem
from qplan.planners import autotos_text as say
from qplan.planners.autotos_domains import sokoban_plan
from qplan.sandbox.jail import Sandbox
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


MUTATES = """```python
def get_successor_states(state, grid):
    r, c = state['at-player']
    state['at-player'] = (r, c)
    state['at-stone'].append((r, c))
    return []
```"""
GOAL = """```python
def is_goal(state, grid):
    return all(grid[r][c] == 2 for r, c in state['at-stone'])
```"""


def _clean_log(events, replies) -> str:
    """qplan's events, each prompt followed by its reply, in the layout of AutoToS's recorded logs."""
    out, replies, system = [], list(replies), False
    for kind, text in events:
        if kind == "prompt":
            out += ["AutoToS prompt:", text, "Model response:", replies.pop(0), ""]
            system = False
        else:
            out += [] if system else ["System message:"]
            out.append(text)
            system = True
    return "\n".join(out) + "\n"


def test_the_replay_finds_the_unit_test_order_the_log_shows(tmp_path, worlds):
    """AutoToS lists Sokoban's unit-test folder with os.listdir: on another file system the
    soundness messages name another instance's grid first; the replay finds that order."""
    replies = [MUTATES, GOAL] + [MUTATES] * 9
    folder = tmp_path / "scripted-noval_logs"
    folder.mkdir()
    unordered = ["p03.pddl", "p01.pddl", "p02.pddl"]
    assert unordered != sorted(p.name for p in (SOKOBAN / "unittests_instances").glob("*.pddl"))
    seed = Log(path=folder / "x.txt", domain="sokoban", complex_validation=False, replies=replies,
               prompts=[], system=[], events=[])
    with Sandbox() as box:
        recorded = _replay_once(seed, None, box, "sorted", unit_order=unordered)
        assert recorded.stop == say.SUCCESSOR_LIMIT and recorded.replies_left == 0
        first_grid = str(sokoban_problem(SOKOBAN / "unittests_instances" / "p03.pddl")[1])
        soundness = [t for k, t in recorded.events if k == "prompt" and "should not change" in t]
        assert len(soundness) == 9 and all(t.startswith(say.sokoban_grid(first_grid)) for t in soundness)
        path = folder / "script_log_scripted.txt"
        path.write_text(_clean_log(recorded.events, replies))
        assert read_log(path).events == recorded.events
        again = replay_log(path, sandbox=box)
    assert again.reproduced, again.differences
    assert any("taken in the order p03.pddl" in note for note in again.notes)
