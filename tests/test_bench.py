import json
import os
import signal
import subprocess
import sys
import time

import pytest
from typer.testing import CliRunner

from qplan.bench.driver import Bench
from qplan.bench.plan import BenchConfig
from qplan.bench.results import ResultsFile, iter_results
from qplan.cli.main import app
from qplan.core.errors import InputFileError, UsageError
from qplan.llm.fake import scripted
from qplan.llm.providers import import_litellm
from tests.bench_helpers import plan_reply, problem_folder
from tests.conftest import ctrl_c_works

runner = CliRunner()


def comparable(path):
    rows = []
    for r in iter_results(path):
        d = r.model_dump(exclude={"wall_s", "world_s", "llm_s", "run_id"})  # times vary; run ids are unique per run
        d["search_stats"] = (d["search_stats"] or {}) and {k: v for k, v in d["search_stats"].items()
                                                            if k != "search_time_s"}
        rows.append(json.dumps(d, sort_keys=True))
    return sorted(rows)


@pytest.mark.slow
def test_bench_writes_results_traces_and_manifest(tmp_path):
    folder = problem_folder(tmp_path)
    out = tmp_path / "run"
    result = runner.invoke(app, ["bench", str(folder), "--planner", "classical,classical:astar-lmcut",
                                 "--seeds", "1,2", "--out", str(out)])
    assert result.exit_code == 0, result.stderr
    rows = list(iter_results(out / "results.jsonl"))
    assert len(rows) == 3 * 2 * 2
    assert {(r.planner, r.seed) for r in rows} == {(p, s) for p in ("classical", "classical:astar-lmcut") for s in (1, 2)}
    assert len(list((out / "traces").glob("*.json"))) == 12
    manifest = json.loads((out / "run.json").read_text())
    assert manifest["budget"] == 20 and manifest["seeds"] == [1, 2] and manifest["accounting"] == "unique"
    assert manifest["versions"]["qplan"] and len(manifest["prompt_templates_sha256"]) == 64
    assert manifest["sessions"][0]["ended"] and manifest["sessions"][0]["runs_finished"] == 12
    assert "12 runs finished" in result.stdout


def test_rerun_skips_finished_runs(tmp_path):
    folder = problem_folder(tmp_path)
    out = tmp_path / "run"
    args = ["bench", str(folder), "--planner", "classical", "--out", str(out)]
    assert runner.invoke(app, args).exit_code == 0
    again = runner.invoke(app, args)
    assert again.exit_code == 0 and "nothing left to run: all 3 runs are already in" in again.stdout
    assert "mean WMQ" not in again.stdout
    assert len(list(iter_results(out / "results.jsonl"))) == 3
    assert len(json.loads((out / "run.json").read_text())["sessions"]) == 2


@pytest.mark.slow
def test_resume_after_a_crash_with_a_truncated_line_loses_and_duplicates_nothing(tmp_path):
    folder = problem_folder(tmp_path, count=4)
    out = tmp_path / "run"
    args = ["bench", str(folder), "--planner", "classical", "--out", str(out)]
    assert runner.invoke(app, args).exit_code == 0
    path = out / "results.jsonl"
    lines = path.read_text().splitlines(keepends=True)
    # As if killed while writing the last two: one line gone, one cut in half.
    path.write_text("".join(lines[:2]) + lines[2][: len(lines[2]) // 2])
    assert len(list(iter_results(path))) == 2  # the partial line does not break a read
    again = runner.invoke(app, args)
    assert again.exit_code == 0 and "2 runs finished (2 already done)" in again.stdout
    rows = list(iter_results(path))
    assert sorted(r.problem for r in rows) == [f"blocksworld/p00{i}.pddl" for i in range(1, 5)]
    assert all(line.endswith("\n") for line in path.read_text().splitlines(keepends=True))


def test_a_damaged_line_in_the_middle_is_an_error(tmp_path):
    path = tmp_path / "results.jsonl"
    path.write_text('{"broken": \n{"also": 1}\n')
    with pytest.raises(InputFileError, match="results.jsonl:1"):
        list(iter_results(path))


@pytest.mark.slow
def test_jobs_4_equals_jobs_1(tmp_path):
    folder = problem_folder(tmp_path, count=4)
    for jobs in (1, 4):
        assert runner.invoke(app, ["bench", str(folder), "--planner", "classical,classical:gbfs-ff",
                                   "--out", str(tmp_path / f"j{jobs}"), "--jobs", str(jobs)]).exit_code == 0
    assert comparable(tmp_path / "j1" / "results.jsonl") == comparable(tmp_path / "j4" / "results.jsonl")


def test_jobs_4_equals_jobs_1_with_a_model(tmp_path):
    folder = problem_folder(tmp_path, count=4)
    scripted("bench").default = plan_reply
    for jobs in (1, 4):
        result = runner.invoke(app, ["bench", str(folder), "--planner", "boomerang,io", "--model", "fake/bench",
                                     "--out", str(tmp_path / f"j{jobs}"), "--jobs", str(jobs), "--cache", "off",
                                     "--max-steps", "3"])
        assert result.exit_code == 0, result.stderr
    one, four = comparable(tmp_path / "j1" / "results.jsonl"), comparable(tmp_path / "j4" / "results.jsonl")
    assert len(one) == 8 and one == four


@pytest.mark.slow
def test_max_cost_stops_starting_runs(tmp_path):
    folder = problem_folder(tmp_path, count=5)
    model = scripted("priced")
    model.default = plan_reply
    # A made-up price in litellm's own map: the I/O reply is 4 tokens, so 0.01 USD a call.
    import_litellm().register_model({"fake/priced": {"input_cost_per_token": 0.0, "output_cost_per_token": 0.0025,
                                                      "litellm_provider": "fake", "mode": "chat"}})
    result = runner.invoke(app, ["bench", str(folder), "--planner", "io", "--model", "fake/priced",
                                 "--out", str(tmp_path / "run"), "--max-cost", "0.025", "--cache", "off"])
    assert result.exit_code == 1 and "max-cost" in result.stderr
    rows = list(iter_results(tmp_path / "run" / "results.jsonl"))
    assert len(rows) == 2 and sum(r.cost_usd for r in rows) == pytest.approx(0.02)


def test_dry_run_counts_runs_and_runs_nothing(tmp_path):
    folder = problem_folder(tmp_path, count=3)
    result = runner.invoke(app, ["bench", str(folder), "--planner", "boomerang,classical", "--model", "openai/gpt-4o",
                                 "--seeds", "1,2", "--out", str(tmp_path / "run"), "--dry-run"])
    assert result.exit_code == 0, result.stderr
    assert "12 runs (0 already in" in result.stdout and "6 to run" not in result.stdout
    assert "boomerang: 6 runs" in result.stdout and "$" in result.stdout
    assert not (tmp_path / "run" / "results.jsonl").exists()


def test_bench_usage_errors(tmp_path):
    folder = problem_folder(tmp_path, count=1)
    cases = [
        (["--planner", "nope"], "unknown planner"),
        (["--planner", "boomerang"], "need a model"),
        (["--planner", "classical", "--seeds", "a,b"], "--seeds"),
        (["--planner", "classical", "--cache", "maybe"], "cache mode"),
    ]
    for extra, message in cases:
        result = runner.invoke(app, ["bench", str(folder), "--out", str(tmp_path / "r"), *extra])
        assert result.exit_code == 2 and message in result.stderr, (extra, result.stderr)
    missing = runner.invoke(app, ["bench", str(tmp_path / "nowhere"), "--planner", "classical"])
    assert missing.exit_code == 2 and "no such file or folder" in missing.stderr


def test_a_run_folder_keeps_one_budget(tmp_path):
    folder = problem_folder(tmp_path, count=1)
    out = tmp_path / "run"
    Bench(BenchConfig(problems=[str(folder)], planners=["classical"], out=out)).run()
    with pytest.raises(UsageError, match="budget=20"):
        Bench(BenchConfig(problems=[str(folder)], planners=["classical"], out=out, budget=10)).run()


INTERRUPTIBLE = """
import sys
from qplan.llm.fake import scripted
from tests.bench_helpers import plan_reply
model = scripted("slow")
model.default = plan_reply
model.latency_s = 0.4
from qplan.cli.main import main
sys.argv = ["qplan", "bench", sys.argv[1], "--planner", "io", "--model", "fake/slow", "--out", sys.argv[2],
            "--cache", "off", "--jobs", "2"]
main()
"""


@pytest.mark.slow
def test_ctrl_c_keeps_finished_runs_and_says_how_to_resume(tmp_path):
    folder = problem_folder(tmp_path, count=12)
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-c", INTERRUPTIBLE, str(folder), str(out)], cwd=os.getcwd(),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=ctrl_c_works)
    results = out / "results.jsonl"
    deadline = time.time() + 240  # a loaded machine takes long to import litellm in the child
    while time.time() < deadline and (not results.exists() or len(results.read_text().splitlines()) < 2):
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    assert "rerun the same command to resume" in stderr and "Traceback" not in stderr
    kept = list(iter_results(results))
    assert 2 <= len(kept) < 12
    assert ResultsFile(results).repair() == 0  # no partial line left behind
    assert json.loads((out / "run.json").read_text())["sessions"][-1]["ended"]
