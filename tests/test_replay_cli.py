"""``qplan replay`` of what a bench wrote: it finds the run's cache, says what a file is, and its help."""

import json
import os
import shutil
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from qplan.cli.main import app
from qplan.llm.fake import scripted
from tests.bench_helpers import bench_with_fake_model
from tests.conftest import DOMAINS, ROOT

runner = CliRunner()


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
    run = tmp_path / "demo-out" / "local"
    # The bench in this process (it is not what the test is about); the replay in a fresh one.
    bench = runner.invoke(app, ["bench", str(DOMAINS / "blocksworld" / "problems" / "p001.pddl"), "--planner",
                                "boomerang", "--model", "local/gemma3-270m", "--max-steps", "1", "-o", "max_tokens=24",
                                "--out", str(run)], env={"QPLAN_HOME": str(home)})
    assert bench.exit_code == 0, bench.stderr
    trace = next((run / "traces").iterdir())
    # Replayed from another folder with another QPLAN_HOME, as a user would after `make demo`.
    env = {**os.environ, "PYTHONPATH": str(ROOT), "QPLAN_HOME": str(tmp_path / "other-home")}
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
