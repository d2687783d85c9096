"""Files outside PDDL's grammar, or shaped to exhaust the reader, are refused in one line when
they are loaded, naming the file and line."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from qplan.cli.main import app
from qplan.core.errors import PDDLError
from qplan.domains.load import load_problem
from tests.conftest import DOMAINS

runner = CliRunner()
BW = DOMAINS / "blocksworld" / "domain.pddl"
PROBLEM = """(define (problem p) (:domain blocksworld)
  (:objects {objects})
  (:init (handempty) {init})
  (:goal (and {goal})))
"""


def _problem(tmp_path, objects="a b", init="(ontable a) (ontable b) (clear a) (clear b)", goal="(on a b)"):
    path = tmp_path / "p.pddl"
    path.write_text(PROBLEM.format(objects=objects, init=init, goal=goal))
    return path


def _one_line(result, *words):
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("qplan: "), result.stderr
    for word in words:
        assert word in lines[0], lines[0]
    assert "Traceback" not in result.stderr and "internal error" not in result.stderr


@pytest.mark.parametrize("planner", ["bfs", "classical"])
def test_object_names_outside_the_grammar_are_refused_at_load_time_by_every_planner(tmp_path, planner):
    path = _problem(tmp_path, objects='a"<x> b', init='(ontable a"<x>) (ontable b) (clear a"<x>) (clear b)',
                    goal='(on a"<x> b)')
    result = runner.invoke(app, ["solve", str(path), "--domain", str(BW), "--planner", planner])
    assert result.exit_code == 2
    _one_line(result, f"{path}:2", "not a PDDL name")


def test_a_domain_name_shaped_like_a_path_is_refused_in_the_bench_before_any_folder_is_made(tmp_path):
    domain = tmp_path / "d" / "domain.pddl"
    domain.parent.mkdir()
    domain.write_text(BW.read_text().replace("(domain blocksworld)", "(domain x/../../tmp/y)"))
    problem = domain.parent / "p.pddl"
    problem.write_text(PROBLEM.format(objects="a b", init="(ontable a) (ontable b) (clear a) (clear b)",
                                      goal="(on a b)").replace("(:domain blocksworld)", "(:domain x/../../tmp/y)"))
    out = tmp_path / "run"
    result = runner.invoke(app, ["bench", str(domain.parent), "--planner", "bfs", "--out", str(out)])
    assert result.exit_code == 2
    _one_line(result, "x/../../tmp/y", "not a PDDL name", str(domain))
    assert not out.exists()


def test_grammar_allows_what_shipped_and_adl_files_use():
    from qplan.domains.pddl.sexpr import parse

    tree = parse("(define (domain d-1_x) (:functions (total-cost) - number) (:action a :parameters (?x - t)"
                 " :precondition (and (= ?x ?x) (>= (f) 1.5)) :effect (increase (total-cost) 2)))")
    assert tree[1] == ["domain", "d-1_x"]


def test_deep_nesting_is_a_one_line_error_naming_the_file_in_solve_and_bench(tmp_path):
    goal = "(and " * 500 + "(on a b)" + ")" * 500
    path = _problem(tmp_path, goal=goal)
    with pytest.raises(PDDLError, match="nested more than"):
        load_problem(path, BW)
    result = runner.invoke(app, ["solve", str(path), "--domain", str(BW), "--planner", "bfs"])
    assert result.exit_code == 2
    _one_line(result, str(path), "nested more than")
    bench = runner.invoke(app, ["bench", str(path), "--domain", str(BW), "--planner", "bfs",
                                "--out", str(tmp_path / "run")])
    assert bench.exit_code == 2
    _one_line(bench, str(path), "nested more than")


def test_an_unclosed_parenthesis_is_reported_on_its_own_line(tmp_path):
    text = BW.read_text()
    lines = text.splitlines()
    at = next(i for i, line in enumerate(lines) if line.strip() == "(:requirements :strips)")
    lines[at] = lines[at].replace(":strips)", ":strips")
    broken = tmp_path / "domain.pddl"
    broken.write_text("\n".join(lines) + "\n")
    with pytest.raises(PDDLError) as caught:
        load_problem(DOMAINS / "blocksworld" / "problems" / "p001.pddl", broken)
    assert f"{broken}:{at + 1}: '(' is never closed" in str(caught.value)
