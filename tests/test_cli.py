import json
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from qplan.cli.main import app
from tests.conftest import DOMAINS, unsolvable_problem

runner = CliRunner()
P1 = DOMAINS / "blocksworld" / "problems" / "p001.pddl"


def run(*args: str):
    return runner.invoke(app, [str(a) for a in args])


def one_error_line(result) -> str:
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.output + result.stderr
    return lines[0]


def test_solve_json_prints_one_run_result():
    result = run("solve", P1, "--planner", "classical:astar-lmcut", "--budget", "1000", "--json")
    assert result.exit_code == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["success"] and data["status"] == "solved" and data["planner"] == "classical:astar-lmcut"
    assert data["plan_length"] == data["optimal_length"] == len(data["plan"])
    assert data["accounting"] == "unique" and data["budget"] == 1000


def test_solve_writes_a_trace(tmp_path):
    trace = tmp_path / "out" / "trace.json"
    result = run("solve", P1, "--trace", trace, "--budget", "1000")
    assert result.exit_code == 0
    data = json.loads(trace.read_text())
    assert data["planner"] == "classical" and data["events"][0]["kind"] == "note"
    assert "wmq=" in result.stdout  # plain output when not a terminal


def test_solve_over_budget_exits_1_with_a_reason():
    result = run("solve", P1, "--planner", "classical:astar-blind", "--budget", "1")
    assert result.exit_code == 1
    assert "budget exhausted" in one_error_line(result)


def test_unknown_planner_is_a_usage_error():
    result = run("solve", P1, "--planner", "magic")
    assert result.exit_code == 2
    assert "unknown planner 'magic'" in one_error_line(result)


def test_missing_problem_file_is_a_usage_error(tmp_path):
    result = run("solve", tmp_path / "nope.pddl")
    assert result.exit_code == 2
    assert "problem file not found" in one_error_line(result)


def test_missing_domain_is_a_usage_error(tmp_path):
    problem = tmp_path / "a" / "b" / "p.pddl"
    problem.parent.mkdir(parents=True)
    problem.write_text(P1.read_text())
    result = run("solve", problem)
    assert result.exit_code == 2 and "pass --domain" in one_error_line(result)


def test_malformed_pddl_is_a_usage_error(tmp_path):
    bad = tmp_path / "bad.pddl"
    bad.write_text("(define (problem x) (:domain blocksworld) (:objects a) (:init (ontable a)")
    result = run("solve", bad, "--domain", DOMAINS / "blocksworld" / "domain.pddl")
    assert result.exit_code == 2
    assert "never closed" in one_error_line(result)


def test_bad_accounting_policy_is_a_usage_error():
    result = run("solve", P1, "--accounting", "lenient")
    assert result.exit_code == 2 and "accounting" in one_error_line(result)


def test_unsolvable_problem_is_a_failure(tmp_path):
    problem = unsolvable_problem(tmp_path)
    result = run("solve", problem)
    assert result.exit_code == 1
    assert "unsolvable" in one_error_line(result)


def test_validate_valid_invalid_and_goal_not_reached(tmp_path):
    plan = json.loads((P1.parent / "meta.json").read_text())["problems"]["p001.pddl"]["optimal_plan"]
    good = tmp_path / "good.plan"
    good.write_text("\n".join(f"({a.replace('(', ' ').replace(',', ' ').rstrip(')')})" for a in plan))
    result = run("validate", DOMAINS / "blocksworld" / "domain.pddl", P1, good, "--val")
    assert result.exit_code == 0, result.output
    assert result.stdout.startswith("valid") and "VAL: valid (agrees)" in result.stdout

    short = tmp_path / "short.plan"
    short.write_text("\n".join(plan[:-1]))
    result = run("validate", DOMAINS / "blocksworld" / "domain.pddl", P1, short, "--json")
    assert result.exit_code == 1
    data = json.loads(result.stdout)
    assert not data["valid"] and data["unmet_goals"] and data["failed_step"] is None

    broken = tmp_path / "broken.plan"
    broken.write_text("; header\n" + "\n".join([plan[0], plan[0]]))
    result = run("validate", DOMAINS / "blocksworld" / "domain.pddl", P1, broken, "--json", "--val")
    data = json.loads(result.stdout)
    assert result.exit_code == 1 and data["failed_step"] == 2 and data["failed_line"] == 3
    assert data["val_agrees"]


def test_validate_missing_plan_file(tmp_path):
    result = run("validate", DOMAINS / "blocksworld" / "domain.pddl", P1, tmp_path / "none.plan")
    assert result.exit_code == 2 and "plan file not found" in one_error_line(result)


def test_generate_writes_a_set_and_rejects_unknown_domains(tmp_path):
    result = run("generate", "grippers", "--count", "2", "--seed", "5", "--out", tmp_path / "g")
    assert result.exit_code == 0, result.output
    assert "wrote 2 grippers problems" in result.stdout
    meta = json.loads((tmp_path / "g" / "meta.json").read_text())
    assert set(meta["problems"]) == {"p001.pddl", "p002.pddl"}
    result = run("generate", "chess", "--out", tmp_path / "c")
    assert result.exit_code == 2 and "no generator for domain 'chess'" in one_error_line(result)


def test_planners_lists_the_registry_as_json():
    result = run("planners", "--json")
    names = [p["name"] for p in json.loads(result.stdout)]
    assert "classical" in names and "classical:wastar-cg" in names


def test_help_does_not_import_heavy_dependencies():
    code = (
        "import sys\n"
        "from qplan.cli.main import app\n"
        "try:\n    app(['--help'])\nexcept SystemExit:\n    pass\n"
        "heavy = sorted(m for m in ('pddlgym', 'litellm', 'matplotlib') if m in sys.modules)\n"
        "print('HEAVY', heavy)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert "HEAVY []" in out
    for command in ("solve", "validate", "generate", "planners"):
        assert command in out


@pytest.mark.parametrize("command", ["solve", "validate", "generate", "planners"])
def test_each_command_has_help(command):
    result = run(command, "--help")
    assert result.exit_code == 0 and "Usage" in result.stdout


@pytest.mark.parametrize("args", [["solve", "P", "--budget", "-1"], ["bench", "P", "-p", "bfs", "--jobs", "0"],
                                  ["solve", "P", "--no-such-option"], ["llm", "log", "--limit", "0"]])
def test_a_wrong_option_value_is_one_line_not_the_usage_text(args):
    problem = str(DOMAINS / "blocksworld" / "problems" / "p001.pddl")
    result = runner.invoke(app, [problem if a == "P" else a for a in args])
    assert result.exit_code == 2
    line = one_error_line(result)
    assert "Usage:" not in result.stderr and f"see 'qplan {args[0]}" in line


def test_a_domain_file_given_as_the_problem_says_so():
    result = runner.invoke(app, ["solve", str(DOMAINS / "blocksworld" / "domain.pddl")])
    assert result.exit_code == 2
    assert "is a domain file, not a problem" in one_error_line(result)


@pytest.mark.slow
def test_a_missing_api_key_fails_before_litellm_loads_and_prints_no_result_line(tmp_path):
    import os

    problem = str(DOMAINS / "blocksworld" / "problems" / "p001.pddl")
    env = {k: v for k, v in os.environ.items() if not k.endswith("_API_KEY")}
    env["QPLAN_HOME"] = str(tmp_path)
    code = ("import sys\nfrom qplan.cli.main import main\ntry:\n    main()\nfinally:\n"
            "    print('litellm imported:', 'litellm' in sys.modules, file=sys.stderr)\n")
    done = subprocess.run([sys.executable, "-c", code, "solve", problem, "-p", "boomerang", "--model", "openai/gpt-4o"],
                          capture_output=True, text=True, env=env, timeout=120)
    assert done.returncode == 2, done.stderr
    assert done.stdout == ""
    assert "missing credentials" in done.stderr and "OPENAI_API_KEY" in done.stderr
    assert "litellm imported: False" in done.stderr


def test_planners_at_80_columns_shows_every_option_whole(monkeypatch):
    import json as _json

    monkeypatch.setenv("COLUMNS", "80")
    listed = _json.loads(runner.invoke(app, ["planners", "--json"]).stdout)
    out = runner.invoke(app, ["planners"], env={"COLUMNS": "80"})
    assert out.exit_code == 0, out.stderr
    assert "…" not in out.stdout
    cells = {line.split("│")[3].strip() for line in out.stdout.splitlines() if line.count("│") >= 4}
    for row in listed:
        for key, info in row["options"].items():
            assert f"{key}={info['default']}" in cells, (row["name"], key)
