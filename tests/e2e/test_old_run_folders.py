"""A run folder written before the driver was rebuilt (qplan 0.1.0 at commit 5ade435, checked in
under tests/data/run_before_driver) still resumes, replays and reports."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from qplan.bench.results import iter_results, load_results
from qplan.bench.tracefile import load_trace

ROOT = Path(__file__).resolve().parents[2]
OLD = ROOT / "tests" / "data" / "run_before_driver"
PROBLEMS = ["domains/blocksworld/problems/p001.pddl", "domains/blocksworld/problems/p002.pddl",
            "domains/grippers/problems/p001.pddl"]


@pytest.fixture
def old_run(tmp_path) -> Path:
    folder = tmp_path / "old"
    shutil.copytree(OLD, folder)
    return folder


def qplan(*args, home: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "qplan", *map(str, args)], cwd=ROOT, capture_output=True, text=True,
                          env={**__import__("os").environ, "QPLAN_HOME": str(home)}, timeout=300)


def test_an_old_folder_resumes_with_nothing_left_to_run(old_run, tmp_path):
    before = (old_run / "results.jsonl").read_text()
    done = qplan("bench", *PROBLEMS, "--planner", "bfs,classical", "--out", old_run, home=tmp_path / "home")
    assert done.returncode == 0, done.stderr
    assert "nothing left to run: all 6 runs are already in" in done.stdout
    assert (old_run / "results.jsonl").read_text() == before
    sessions = json.loads((old_run / "run.json").read_text())["sessions"]
    assert len(sessions) == 2 and sessions[-1]["ended"]


def test_an_old_folder_refuses_other_settings_as_before(old_run, tmp_path):
    refused = qplan("bench", *PROBLEMS, "--planner", "bfs", "--budget", "5", "--out", old_run, home=tmp_path / "h")
    assert refused.returncode == 2
    assert "holds a bench with budget=20, not 5" in refused.stderr


def test_old_traces_read_typed_and_rerun_exactly(old_run, tmp_path):
    traces = sorted((old_run / "traces").glob("*.json"))
    assert len(traces) == 6
    for path in traces:
        trace = load_trace(path)
        assert trace.config is not None and trace.config.problem_path in PROBLEMS
    bfs = next(p for p in traces if p.name.startswith("bfs-blocksworld-p001"))
    again = qplan("replay", bfs, "--rerun", home=tmp_path / "home")
    assert again.returncode == 0, again.stdout + again.stderr


def test_an_old_folder_reports(old_run, tmp_path):
    rows = load_results([old_run])
    assert len(rows) == len(list(iter_results(old_run / "results.jsonl"))) == 6
    report = qplan("report", old_run, "--format", "json", home=tmp_path / "home")
    assert report.returncode == 0, report.stderr
    table = json.loads(report.stdout)
    assert {row["planner"] for row in table["rows"]} == {"bfs", "classical"}
    assert sum(row["runs"] for row in table["rows"]) == 6
