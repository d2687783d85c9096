"""The Python API: qplan.solve, qplan.bench and qplan.load_results give the CLI's records."""

from __future__ import annotations

import subprocess
import sys

import pytest
from typer.testing import CliRunner

import qplan
from qplan.cli.main import app
from qplan.core.errors import UsageError
from qplan.core.plans import check_plan
from qplan.planners.base import Outcome, Planner
from tests.bench_helpers import problem_folder
from tests.served_helpers import env


class Forward(Planner):
    """Plays inc() until the goal: a planner written in a script."""

    def search(self, task):
        state, plan = task.oracle.initial_state, []
        while not task.oracle.is_goal(state):
            answer = task.oracle.query(state, "inc()")
            plan.append(answer.action)
            state = answer.next_state
        return Outcome(status="solved", plan=plan)


def test_solve_takes_a_world_object_and_a_planner_class(line_world):
    result = qplan.solve(line_world, Forward, budget=10)
    assert result.success and result.plan == ["inc()"] * 5 and result.wmq == 5 and result.planner == "forward"
    assert check_plan(line_world, result.plan).valid and result.world_s is not None
    by_name = qplan.solve(line_world, "bfs", budget=None)
    assert by_name.success and by_name.plan_length == 5


def test_solve_refuses_what_is_neither_a_problem_nor_a_world():
    with pytest.raises(UsageError, match="neither a problem path nor a world model"):
        qplan.solve(object(), "bfs")


@pytest.mark.slow
def test_bench_and_load_results_give_the_rows_the_cli_writes(tmp_path):
    folder = problem_folder(tmp_path, count=2)
    rows = qplan.bench([folder], "bfs", tmp_path / "api", seeds=[0, 1], budget=200)
    cli = CliRunner().invoke(app, ["bench", str(folder), "--planner", "bfs", "--seeds", "0,1", "--budget", "200",
                                   "--out", str(tmp_path / "cli")])
    assert cli.exit_code == 0, cli.stderr
    from_cli = qplan.load_results(tmp_path / "cli" / "results.jsonl")
    keep = ("problem", "planner", "seed", "success", "plan", "wmq", "optimal_length")

    def outcome(rs):
        return sorted(tuple(getattr(r, k) for k in keep) for r in rs)

    assert len(rows) == 4 and outcome(rows) == outcome(from_cli)
    assert qplan.bench([folder], "bfs", tmp_path / "api", seeds=[0, 1], budget=200) == rows  # resumed: the same
    assert len(qplan.load_results(tmp_path / "api", latest=False)) == 4


def test_import_qplan_stays_cheap():
    code = ("import sys, qplan\n"
            "print(sorted(m for m in ('qplan.api', 'qplan.bench', 'pydantic', 'litellm', 'httpx') if m in sys.modules))\n"
            "print(callable(qplan.solve), callable(qplan.bench))\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env(), timeout=60)
    assert done.stdout.splitlines() == ["[]", "True True"], done.stderr
