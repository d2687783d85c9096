"""``--model A,B`` as a grid dimension, the executor options' usage errors, and Ray staying
out of every process that does not ask for it."""

from __future__ import annotations

import json
import subprocess
import sys

from typer.testing import CliRunner

from qplan.bench.report.metrics import grouped
from qplan.bench.results import iter_results
from qplan.cli.main import app
from qplan.llm.fake import scripted
from tests.bench_helpers import plan_reply, problem_folder

runner = CliRunner()


def test_models_are_a_grid_dimension_and_report_has_a_row_per_model_and_planner(tmp_path):
    for name in ("a", "b"):
        scripted(name).default = plan_reply
    folder = problem_folder(tmp_path, count=2)
    out = tmp_path / "run"
    result = runner.invoke(app, ["bench", str(folder), "--planner", "io,classical", "--model", "fake/a,fake/b",
                                 "--seeds", "1,2", "--out", str(out), "--cache", "off"])
    assert result.exit_code == 0, result.stderr
    rows = list(iter_results(out / "results.jsonl"))
    # io: 2 problems x 2 seeds x 2 models; classical needs no model: 2 x 2 once.
    assert sorted((r.planner, r.model) for r in rows) == sorted(
        [("io", m) for m in ("fake/a", "fake/b") for _ in range(4)] + [("classical", None)] * 4)
    assert len(scripted("a").history) == len(scripted("b").history) == 4
    report = runner.invoke(app, ["report", str(out), "--format", "json"])
    assert report.exit_code == 0, report.stderr
    table = {(r["planner"], r["model"]): r["runs"] for r in json.loads(report.stdout)["rows"]}
    assert table == {("io", "fake/a"): 4, ("io", "fake/b"): 4, ("classical", "-"): 4}
    # The figures draw a curve per group, and the groups are per model.
    assert {(p, m) for _, p, m in grouped(rows)} == {("io", "fake/a"), ("io", "fake/b"), ("classical", "-")}
    again = runner.invoke(app, ["bench", str(folder), "--planner", "io,classical", "--model", "fake/a,fake/b",
                                "--seeds", "1,2", "--out", str(out), "--cache", "off"])
    assert again.exit_code == 0 and "nothing left to run: all 12 runs are already in" in again.stdout


def test_dry_run_estimates_each_model_of_a_grid(tmp_path):
    folder = problem_folder(tmp_path, count=1)
    result = runner.invoke(app, ["bench", str(folder), "--planner", "io", "--model", "openai/gpt-4o,openai/gpt-4o-mini",
                                 "--out", str(tmp_path / "run"), "--dry-run"])
    assert result.exit_code == 0, result.stderr
    assert "2 runs (0 already in" in result.stdout
    assert "io (openai/gpt-4o): 1 runs" in result.stdout and "io (openai/gpt-4o-mini): 1 runs" in result.stdout


def test_executor_options_are_checked_before_any_run(tmp_path):
    folder = problem_folder(tmp_path, count=1)
    out = tmp_path / "r"
    cases = [
        (["--executor", "spark"], "unknown executor 'spark'"),
        (["--ray-address", "127.0.0.1:6379"], "need --executor ray"),
        (["--executor", "ray", "--ray-runtime-env", "[1, 2]"], "must be a JSON object"),
        (["--executor", "ray", "--ray-runtime-env", "{nope"], "not valid JSON"),
        (["--executor", "ray", "--ray-address", "nowhere"], "not auto, HOST:PORT"),
        (["--executor", "ray", "--ray-address", "127.0.0.1:9"], "no Ray cluster answers at 127.0.0.1:9"),
    ]
    for extra, message in cases:
        result = runner.invoke(app, ["bench", str(folder), "--planner", "classical", "--out", str(out), *extra])
        assert result.exit_code == 2 and message in result.stderr, (extra, result.stderr)
        assert "Traceback" not in result.stderr and not (out / "results.jsonl").exists()


def test_help_and_local_benches_never_import_ray(tmp_path):
    folder = problem_folder(tmp_path, count=1)
    code = (
        "import sys\n"
        "from qplan.cli.main import app\n"
        "for args in (['--help'], ['bench', '--help']):\n"
        "    try:\n        app(args)\n    except SystemExit:\n        pass\n"
        "print('AFTER HELP', 'ray' in sys.modules)\n"
        f"sys.argv = ['qplan', 'bench', {str(folder)!r}, '--planner', 'classical', '--out', {str(tmp_path / 'run')!r},"
        " '--concurrency', '2']\n"
        "try:\n    app()\nexcept SystemExit:\n    pass\n"
        "print('AFTER BENCH', 'ray' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert "AFTER HELP False" in out and "AFTER BENCH False" in out
    assert "--executor" in out and "--ray-address" in out


def test_dry_run_estimate_follows_the_decision_limit(tmp_path):
    import re

    folder = problem_folder(tmp_path, count=2)
    prompts = {}
    for steps in (1, 2, 20):
        result = runner.invoke(app, ["bench", str(folder), "--planner", "react", "--model", "openai/gpt-4o",
                                     "--max-steps", str(steps), "--out", str(tmp_path / "run"), "--dry-run"])
        assert result.exit_code == 0, result.stderr
        prompts[steps] = float(re.search(r"react: 2 runs, ~([\d.]+)k prompt", result.stdout).group(1))
    assert prompts[1] < prompts[2] < prompts[20]
    assert prompts[20] >= 10 * prompts[1]  # ReAct makes one call per decision
