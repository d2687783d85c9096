"""IPC domains (tests/data/ipc): they load, Fast Downward solves them, VAL accepts every plan,
and bfs through the SAS+ world finds plans VAL accepts on the small ones."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from qplan.bench.run import RunOptions, run_planner
from qplan.core.plans import check_plan
from qplan.domains.load import load_problem
from qplan.domains.validate import run_val
from tests.conftest import ROOT

IPC = ROOT / "tests" / "data" / "ipc"
# Problems whose whole reachable state space bfs covers quickly.
BFS_SMALL = {"blocks", "gripper", "driverlog", "miconic-simpleadl", "psr-small", "visitall-opt11-strips",
             "zenotravel", "tpp", "storage"}
# pddlgym reads these two; the translator is the fallback for the rest.
PDDLGYM_READS = {"blocks", "gripper", "depot", "driverlog"}


def cases() -> list[Path]:
    return sorted(next(p for p in d.glob("*.pddl") if p.name != "domain.pddl")
                  for d in IPC.iterdir() if d.is_dir())


def test_the_sample_covers_the_domains_it_claims():
    assert {p.parent.name for p in cases()} >= BFS_SMALL | PDDLGYM_READS | {"elevators-opt08-strips"}


@pytest.mark.slow
@pytest.mark.parametrize("problem", cases(), ids=lambda p: p.parent.name)
def test_classical_solves_and_val_accepts(problem):
    loaded = load_problem(problem)
    expected = "pddlgym" if problem.parent.name in PDDLGYM_READS else "sas"
    assert loaded.backend == expected
    result, _ = run_planner(loaded, "classical", RunOptions(budget=None))
    assert result.success and result.plan and result.world_model == expected
    assert check_plan(loaded.world, result.plan).valid
    assert run_val(loaded.domain_path, problem, result.plan).valid
    if problem.parent.name in BFS_SMALL:
        sas = load_problem(problem, world="sas")
        found, _ = run_planner(sas, "bfs", RunOptions(budget=None))
        assert found.success and found.world_model == "sas"
        # bfs is optimal in steps, so never longer than A*'s plan in unit-cost domains.
        assert found.plan_length <= result.plan_length or result.plan_cost != result.plan_length
        assert run_val(loaded.domain_path, problem, found.plan).valid
        if found.plan[:-1]:
            assert not run_val(loaded.domain_path, problem, found.plan[:-1]).valid


def test_validate_accepts_ipc_plans_and_cross_checks_val(tmp_path):
    problem = IPC / "satellite" / "p01-pfile1.pddl"
    loaded = load_problem(problem)
    result, _ = run_planner(loaded, "classical", RunOptions(budget=None))
    plan = tmp_path / "plan"
    plan.write_text("".join(f"({a.replace('(', ' ').replace(',', ' ').rstrip(')')})\n" for a in result.plan)
                    + f"; cost = {len(result.plan)} (unit cost)\n")
    out = subprocess.run([sys.executable, "-m", "qplan", "validate", str(loaded.domain_path), str(problem),
                          str(plan), "--val", "--json"], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["valid"] and data["val_valid"] and data["val_agrees"] and data["world_model"] == "sas"
    broken = tmp_path / "broken"
    broken.write_text("\n".join(plan.read_text().splitlines()[1:]) + "\n")
    out = subprocess.run([sys.executable, "-m", "qplan", "validate", str(loaded.domain_path), str(problem),
                          str(broken), "--val", "--json"], capture_output=True, text=True, cwd=ROOT, timeout=120)
    data = json.loads(out.stdout)
    assert out.returncode == 1 and not data["valid"] and data["val_agrees"] and data["failed_step"] is not None
