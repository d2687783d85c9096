"""Planners and world models from other packages, found through entry points."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from qplan.cli.main import app
from qplan.core.plans import check_plan
from qplan.domains.load import load_problem
from tests.plugin_helpers import TILES, example_entry_points, example_installed, on_path, write_dist

runner = CliRunner()


def rows(args: list[str]) -> tuple[object, str]:
    out = runner.invoke(app, args)
    assert out.exit_code == 0, out.stderr
    return json.loads(out.stdout), out.stderr


def test_planners_and_worlds_list_the_plugins_with_their_package(tmp_path):
    with example_installed(tmp_path):
        planners, _ = rows(["planners", "--json"])
        worlds, _ = rows(["worlds", "--json"])
    greedy = {r["name"]: r for r in planners}["greedy-unmet"]
    assert greedy["package"] == "qplan-tiles" and greedy["options"]["max_expansions"]["default"] == 10_000
    assert {r["name"]: r for r in planners}["bfs"]["package"] == "qplan"
    tiles = {r["name"]: r for r in worlds["worlds"]}["tiles"]
    assert tiles["package"] == "qplan-tiles 0.1.0" and tiles["reads"] == ".tiles" and worlds["broken"] == []


def test_a_broken_plugin_is_one_line_and_the_others_still_work(tmp_path):
    broken = write_dist(tmp_path / "broken", "qplan-broken",
                        "[qplan.planners]\nmissing = no_such_module_here:Planner\nnot-a-planner = json:dumps\n"
                        "[qplan.worlds]\nbadworld = no_such_module_either:open_it\n")
    with example_installed(tmp_path), on_path(broken):
        planners, err = rows(["planners", "--json"])
        worlds, werr = rows(["worlds", "--json"])
        solved = runner.invoke(app, ["solve", str(TILES / "p01.tiles"), "--planner", "greedy-unmet", "--json"])
        refused = runner.invoke(app, ["solve", str(TILES / "p01.tiles"), "--planner", "missing"])
    names = {r["name"] for r in planners}
    assert "greedy-unmet" in names and "missing" not in names and "not-a-planner" not in names
    lines = err.strip().splitlines()
    assert len(lines) == 2 and all(line.startswith("qplan: plugin ") for line in lines)
    assert "ModuleNotFoundError" in err and "qplan-broken" in err and "not a subclass" in err
    assert len(werr.strip().splitlines()) == 1 and "badworld" in werr and len(worlds["broken"]) == 1
    assert solved.exit_code == 0 and json.loads(solved.stdout)["success"]
    assert refused.exit_code == 2 and refused.stderr.count("\n") == 1 and "ModuleNotFoundError" in refused.stderr


def test_a_plugin_planner_solves_a_plugin_world_and_its_plan_replays(tmp_path):
    with example_installed(tmp_path):
        out = runner.invoke(app, ["solve", str(TILES / "p02.tiles"), "--planner", "greedy-unmet", "--budget", "500",
                                  "--json"])
        uri = runner.invoke(app, ["solve", "tiles:3x3/seed=5/moves=6", "--planner", "bfs", "--budget", "500",
                                  "--json"])
        world = load_problem(TILES / "p02.tiles").world
    row = json.loads(out.stdout)
    assert out.exit_code == 0 and row["success"] and row["world_model"] == "tiles" and row["domain"] == "tiles"
    assert row["optimal_length"] == 8 and row["plan_length"] >= 8  # meta.json beside the files, as for PDDL sets
    verdict = check_plan(world, row["plan"])
    assert verdict.valid and verdict.executed == row["plan_length"]
    by_uri = json.loads(uri.stdout)
    assert uri.exit_code == 0 and by_uri["success"] and by_uri["plan_length"] == 6


def test_plugin_planners_see_only_the_oracle_and_the_view(tmp_path):
    probe = tmp_path / "probe"
    probe.mkdir()
    (probe / "qplan_probe.py").write_text(
        "from qplan.planners.base import Outcome, Planner\n"
        "SEEN = {}\n"
        "class Probe(Planner):\n"
        "    '''Looks at what it was given.'''\n"
        "    def search(self, task):\n"
        "        SEEN['fields'] = sorted(vars(task))\n"
        "        SEEN['view_can_step'] = hasattr(task.view, 'step')\n"
        "        SEEN['problem_has_world'] = hasattr(task.problem, 'world')\n"
        "        return Outcome(status='no_plan')\n")
    dist = write_dist(probe, "qplan-probe", "[qplan.planners]\nprobe = qplan_probe:Probe\n")
    with example_installed(tmp_path), on_path(dist):
        out = runner.invoke(app, ["solve", str(TILES / "p01.tiles"), "--planner", "probe", "--json"])
        import qplan_probe

        seen = dict(qplan_probe.SEEN)
        del sys.modules["qplan_probe"]
    assert out.exit_code == 1 and json.loads(out.stdout)["status"] == "no_plan"
    assert "world" not in seen["fields"] and not seen["view_can_step"] and not seen["problem_has_world"]


@pytest.mark.slow
def test_a_bench_runs_plugin_planners_on_a_folder_of_plugin_problems(tmp_path):
    with example_installed(tmp_path):
        out = runner.invoke(app, ["bench", str(TILES), "--planner", "bfs,greedy-unmet", "--budget", "5000",
                                  "--out", str(tmp_path / "run"), "--jobs", "2"])
    assert out.exit_code == 0, out.stderr
    from qplan.api import load_results

    results = load_results(tmp_path / "run")
    assert len(results) == 6 and all(r.success for r in results)
    bfs = {r.problem: r for r in results if r.planner == "bfs"}
    assert sorted(r.plan_length for r in bfs.values()) == [6, 8, 10]  # breadth-first: the optimal lengths
    assert all(r.optimal and r.world_s is not None for r in bfs.values())


def test_qplan_help_reads_no_plugin_and_imports_nothing_heavy(tmp_path):
    broken = write_dist(tmp_path / "broken", "qplan-broken", "[qplan.planners]\nboom = no_such_module_here:X\n")
    code = ("import sys, runpy; sys.argv = ['qplan', '--help']\n"
            "try:\n    runpy.run_module('qplan', run_name='__main__')\nexcept SystemExit:\n    pass\n"
            "heavy = [m for m in ('litellm', 'pddlgym', 'matplotlib', 'ray', 'fastapi', 'httpx', 'uvicorn',"
            " 'importlib.metadata', 'qplan.core.plugins') if m in sys.modules]\n"
            "print('HEAVY', heavy)\n")
    from tests.served_helpers import env

    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60,
                          env=env(PYTHONPATH=f"{broken}:{env()['PYTHONPATH']}"))
    assert "serve-world" in done.stdout and "worlds" in done.stdout and "optimal" in done.stdout
    assert "HEAVY []" in done.stdout and "boom" not in done.stdout + done.stderr


def test_the_example_entry_points_are_those_of_its_pyproject():
    text = example_entry_points()
    assert "[qplan.worlds]\ntiles = qplan_tiles.world:open_tiles" in text
    assert "greedy-unmet = qplan_tiles.planner:GreedyUnmet" in text
