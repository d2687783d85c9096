import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import pytest

from qplan.core.fastdownward import driver_path, search_config
from qplan.core.plans import check_plan
from qplan.domains.load import load_problem
from qplan.domains.problemset import generate_set
from tests.conftest import DOMAINS
from tests.search_helpers import strips_shortest_plan

SETS = {"blocksworld": 100, "grippers": 100, "logistics": 100, "gripper": 100}


def meta(domain: str) -> dict:
    return json.loads((DOMAINS / domain / "problems" / "meta.json").read_text())


@pytest.mark.parametrize("domain", SETS)
def test_shipped_set_is_complete_and_its_recorded_plans_are_optimal_length_and_valid(domain):
    problems = meta(domain)["problems"]
    files = sorted((DOMAINS / domain / "problems").glob("*.pddl"))
    assert len(files) == SETS[domain] == len(problems)
    lengths = []
    for path in files:
        entry = problems[path.name]
        world = load_problem(path).world
        ok = check_plan(world, entry["optimal_plan"]).valid
        assert ok, path
        assert len(entry["optimal_plan"]) == entry["optimal_length"]
        lengths.append(entry["optimal_length"])
    assert all(4 <= n <= 20 for n in lengths)
    assert len(set(lengths)) >= 5  # a spread of difficulties, not one size


@pytest.mark.slow
@pytest.mark.parametrize("domain", SETS)
def test_shipped_optimal_lengths_match_fast_downward(domain, tmp_path):
    """Fast Downward's A* with LM-cut (run_fd's search), its translator run once for the whole
    set: starting Python and importing the translator cost more than translating a problem."""
    problems = meta(domain)["problems"]
    folder = DOMAINS / domain / "problems"
    bin_dir = driver_path().parent / "builds" / "release" / "bin"
    sas = {name: tmp_path / f"{name}.sas" for name in problems}
    triples = [str(a) for name in problems for a in (DOMAINS / domain / "domain.pddl", folder / name, sas[name])]
    subprocess.run([sys.executable, "-c", _TRANSLATE_ALL, *triples], check=True, env={**os.environ, "PYTHONPATH": str(bin_dir)},
                   stdout=subprocess.DEVNULL, timeout=600)

    def fd_length(name: str) -> int:
        plan = tmp_path / f"{name}.plan"
        with sas[name].open() as task:
            subprocess.run([str(bin_dir / "downward"), "--search", search_config("astar", "lmcut"),
                            "--internal-plan-file", str(plan)], stdin=task, stdout=subprocess.DEVNULL, check=True,
                           timeout=300)
        return sum(1 for line in plan.read_text().splitlines() if line.startswith("("))

    with ThreadPoolExecutor(max_workers=2) as pool:
        found = dict(zip(problems, pool.map(fd_length, problems), strict=True))
    assert found == {name: entry["optimal_length"] for name, entry in problems.items()}


# Fast Downward's translator, in one interpreter for many tasks; arguments: domain, problem, output.
_TRANSLATE_ALL = """
import sys
from fast_downward.translate import main, options
for domain, problem, out in zip(*[iter(sys.argv[1:])] * 3):
    options.set_options([domain, problem, "--sas-file", out])
    main.main()
"""


@pytest.mark.slow
@pytest.mark.parametrize("domain", SETS)
def test_optimal_lengths_agree_with_breadth_first_search(domain):
    """An independent check of Fast Downward's optimality on the first problems of each set."""
    problems = meta(domain)["problems"]
    for name in list(problems)[:8]:
        world = load_problem(DOMAINS / domain / "problems" / name).world
        plan = strips_shortest_plan(world)
        assert plan is not None and len(plan) == problems[name]["optimal_length"], name
        assert check_plan(world, plan).valid, name  # and pddlgym's transitions agree it works


def test_generation_is_deterministic_and_reproduces_the_shipped_set(tmp_path):
    for domain in ("blocksworld", "logistics"):
        generate_set(domain, 3, 0, tmp_path / domain)
        for index in (1, 2, 3):
            name = f"p{index:03d}.pddl"
            assert (tmp_path / domain / name).read_text() == (DOMAINS / domain / "problems" / name).read_text()
        assert (tmp_path / domain / "domain.pddl").is_file()  # copied so the folder stands alone


def test_other_seed_gives_other_problems(tmp_path):
    generate_set("blocksworld", 2, 7, tmp_path / "a")
    generate_set("blocksworld", 2, 7, tmp_path / "b")
    generate_set("blocksworld", 2, 8, tmp_path / "c")
    a = (tmp_path / "a" / "p001.pddl").read_text()
    assert a == (tmp_path / "b" / "p001.pddl").read_text()
    assert a != (tmp_path / "c" / "p001.pddl").read_text()


def test_a_folder_holding_a_set_is_described_by_what_it_holds(tmp_path):
    from typer.testing import CliRunner

    from qplan.cli.main import app

    out = tmp_path / "set"
    first = CliRunner().invoke(app, ["generate", "blocksworld", "--count", "2", "--out", str(out), "--min-length", "0",
                                     "--max-length", "8"])
    assert first.exit_code == 0, first.stderr
    again = CliRunner().invoke(app, ["generate", "blocksworld", "--count", "2", "--out", str(out)])
    assert again.exit_code == 2
    assert "already holds 2 problems, a domain file and meta.json" in again.stderr, again.stderr
