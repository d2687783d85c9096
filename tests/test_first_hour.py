"""What a new user meets in the first hour (issue 13, items 5, 6, 11 and the smaller ones)."""

import json
import os
import shutil
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from qplan.cli.main import app
from qplan.core.records import RunResult
from qplan.llm.fake import scripted
from tests.bench_helpers import plan_reply, problem_folder
from tests.conftest import DOMAINS, ROOT

runner = CliRunner()


def test_version():
    import qplan

    out = runner.invoke(app, ["--version"])
    assert out.exit_code == 0 and out.stdout.strip() == f"qplan {qplan.__version__}"


def test_generate_refuses_a_folder_with_older_problems_and_force_replaces_them(tmp_path):
    out = tmp_path / "set"
    assert runner.invoke(app, ["generate", "blocksworld", "--count", "5", "--out", str(out)]).exit_code == 0
    again = runner.invoke(app, ["generate", "blocksworld", "--count", "3", "--seed", "1", "--out", str(out)])
    assert again.exit_code == 2 and "already holds" in again.stderr and "--force" in again.stderr
    assert sorted(p.name for p in out.glob("p*.pddl")) == [f"p00{i}.pddl" for i in range(1, 6)]  # untouched
    forced = runner.invoke(app, ["generate", "blocksworld", "--count", "3", "--seed", "1", "--out", str(out), "--force"])
    assert forced.exit_code == 0, forced.stderr
    meta = json.loads((out / "meta.json").read_text())
    assert sorted(p.name for p in out.glob("p*.pddl")) == sorted(meta["problems"]) == ["p001.pddl", "p002.pddl",
                                                                                     "p003.pddl"]


def test_generate_help_and_cooking_meta_name_the_search_that_is_used(tmp_path):
    text = " ".join(runner.invoke(app, ["generate", "--help"]).stdout.split())
    assert "A* search over the simulator" in text and "breadth-first" not in text
    meta = json.loads((DOMAINS / "cooking" / "problems" / "meta.json").read_text())
    assert meta["optimal_planner"].startswith("A*")


def bench_with_fake_model(tmp_path, home):
    folder = problem_folder(tmp_path, count=2)
    scripted("fh").default = plan_reply
    out = tmp_path / "run"
    env = {"QPLAN_HOME": str(home)}
    result = runner.invoke(app, ["bench", str(folder), str(DOMAINS / "grippers" / "problems" / "p001.pddl"),
                                 "--planner", "boomerang", "--model", "fake/fh", "--out", str(out)], env=env)
    assert result.exit_code == 0, result.stderr
    return out, result


def test_names_say_the_domain_and_rows_name_their_trace_and_run(tmp_path):
    out, result = bench_with_fake_model(tmp_path, tmp_path / "home")
    assert "boomerang s0 blocksworld p001.pddl:" in result.stderr
    assert "boomerang s0 grippers p001.pddl:" in result.stderr
    assert "start boomerang s0 blocksworld p001.pddl" in result.stderr  # said before the run ends
    names = sorted(p.name for p in (out / "traces").iterdir())
    assert any(n.startswith("boomerang-blocksworld-p001-s0-") for n in names)
    assert any(n.startswith("boomerang-grippers-p001-s0-") for n in names)
    rows = [RunResult.model_validate_json(line) for line in (out / "results.jsonl").read_text().splitlines()]
    for row in rows:
        trace = json.loads((out / row.trace_file).read_text())
        assert trace["run_id"] == row.run_id and trace["problem"] == row.problem
    assert len({r.run_id for r in rows}) == 3


def test_replay_finds_the_cache_the_run_recorded(tmp_path, monkeypatch):
    home = tmp_path / "demo-out" / "home"
    out, _ = bench_with_fake_model(tmp_path, home)
    manifest = json.loads((out / "run.json").read_text())
    assert manifest["llm_cache"] == str((home / "llm.sqlite3").resolve())
    trace = sorted((out / "traces").iterdir())[0]
    assert json.loads(trace.read_text())["config"]["cache_path"] == str((home / "llm.sqlite3").resolve())
    scripted("fh").default = None  # a rerun must answer from the cache alone
    # The test's own QPLAN_HOME is another, empty one: the recorded path is what makes it work.
    done = runner.invoke(app, ["replay", str(trace), "--rerun"])
    assert done.exit_code == 0, done.stderr
    assert done.stdout.startswith("reproduced:")
    # Moved elsewhere, the cache is named with --home or --cache.
    moved = tmp_path / "elsewhere"
    shutil.move(str(home), moved)
    lost = runner.invoke(app, ["replay", str(trace), "--rerun"])
    assert lost.exit_code == 1 and "--cache FILE or --home DIR" in lost.stderr and "--cache on" not in lost.stderr
    assert runner.invoke(app, ["replay", str(trace), "--rerun", "--home", str(moved)]).exit_code == 0
    assert runner.invoke(app, ["replay", str(trace), "--rerun", "--cache", str(moved / "llm.sqlite3")]).exit_code == 0
    missing = runner.invoke(app, ["replay", str(trace), "--rerun", "--home", str(tmp_path / "nothing")])
    assert missing.exit_code == 2 and "no LLM cache in" in missing.stderr


@pytest.mark.slow
def test_replay_of_a_demo_trace_with_the_local_model(tmp_path):
    pytest.importorskip("llama_cpp", reason="llama-cpp-python is not installed (the 'local' extra)")
    home = tmp_path / "demo-out" / "home"
    env = {**os.environ, "PYTHONPATH": str(ROOT), "QPLAN_HOME": str(home)}
    run = tmp_path / "demo-out" / "local"
    subprocess.run([sys.executable, "-m", "qplan", "bench", str(DOMAINS / "blocksworld" / "problems" / "p001.pddl"),
                    "--planner", "boomerang", "--model", "local/gemma3-270m", "--max-steps", "1", "-o",
                    "max_tokens=24", "--out", str(run)], check=True, env=env, capture_output=True, timeout=600)
    trace = next((run / "traces").iterdir())
    # Replayed from another folder with another QPLAN_HOME, as a user would after `make demo`.
    env["QPLAN_HOME"] = str(tmp_path / "other-home")
    done = subprocess.run([sys.executable, "-m", "qplan", "replay", str(trace), "--rerun"], env=env,
                          capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("reproduced:")


def test_replay_of_a_manifest_or_results_file_says_what_it_is(tmp_path):
    out, _ = bench_with_fake_model(tmp_path, tmp_path / "home")
    for name, what in (("run.json", "a bench manifest (run.json)"), ("results.jsonl", "a results file")):
        done = runner.invoke(app, ["replay", str(out / name)])
        assert done.exit_code == 2 and what in done.stderr and "RUN_DIR/traces/" in done.stderr
        assert done.stderr.count("\n") == 1


def test_replay_help_describes_json_lines():
    text = " ".join(runner.invoke(app, ["replay", "--help"]).stdout.split())
    assert "events as JSON lines" in text and "--home" in text


def test_bench_rejects_a_malformed_problem_before_making_folders(tmp_path):
    bad = tmp_path / "bad"
    bad.mkdir()
    shutil.copyfile(DOMAINS / "blocksworld" / "domain.pddl", bad / "domain.pddl")
    (bad / "p1.pddl").write_text("(define (problem broken")
    out = tmp_path / "run"
    done = runner.invoke(app, ["bench", str(bad), "--planner", "classical", "--out", str(out)])
    assert done.exit_code == 2 and not out.exists()


def test_counts_read_as_english(tmp_path):
    folder = problem_folder(tmp_path, count=1)
    done = runner.invoke(app, ["bench", str(folder), "--planner", "classical", "--out", str(tmp_path / "r")])
    assert "1 run finished" in done.stdout and "1 runs" not in done.stdout
    scripted("one").default = "Action Sequence: pick-up(z)"
    solved = runner.invoke(app, ["solve", str(folder / "p001.pddl"), "--planner", "boomerang", "--model",
                                 "fake/one", "--max-steps", "1", "-o", "format_retries=0"])
    assert "within 1 decision" in solved.stderr and "1 decisions" not in solved.stderr


def test_live_trace_shows_decisions_and_unreadable_replies():
    from rich.console import Console

    from qplan.cli.display import LiveTrace
    from qplan.core.records import LLMCallEvent, StepEvent

    console = Console(record=True, width=120)
    live = LiveTrace(console, 20)
    live(LLMCallEvent(model="fake/x", purpose="propose", step=2, attempt=1, prompt_tokens=5, completion_tokens=3))
    live(StepEvent(index=2, feedback="no action", data={"unparseable": True}))
    text = console.export_text()
    assert "decision 3 propose format re-prompt 1" in text and "decision 3 reply unreadable" in text
