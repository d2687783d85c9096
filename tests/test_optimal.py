"""qplan optimal and bench --optimal: A* with LM-cut, cached beside the problems by content."""

from __future__ import annotations

import json
import shutil

import pytest
from typer.testing import CliRunner

from qplan.cli.main import app
from qplan.domains.load import known_optimal_length
from tests.conftest import DOMAINS

runner = CliRunner()


def folder_of(tmp_path, *names: str):
    folder = tmp_path / "mine"
    folder.mkdir()
    shutil.copyfile(DOMAINS / "blocksworld" / "domain.pddl", folder / "domain.pddl")
    for name in names:
        shutil.copyfile(DOMAINS / "blocksworld" / "problems" / name, folder / name)
    return folder


def shipped_length(name: str) -> int:
    meta = json.loads((DOMAINS / "blocksworld" / "problems" / "meta.json").read_text())
    return meta["problems"][name]["optimal_length"]


def test_optimal_lengths_match_the_shipped_ones_and_are_cached_by_content(tmp_path):
    folder = folder_of(tmp_path, "p001.pddl", "p002.pddl")
    assert known_optimal_length(folder / "p001.pddl") is None  # no meta.json in a user's folder
    first = runner.invoke(app, ["optimal", str(folder), "--json"])
    assert first.exit_code == 0, first.stderr
    rows = {r["problem"].rsplit("/", 1)[1]: r for r in json.loads(first.stdout)}
    assert {n: r["length"] for n, r in rows.items()} == {n: shipped_length(n) for n in ("p001.pddl", "p002.pddl")}
    assert not any(r["cached"] for r in rows.values())
    again = json.loads(runner.invoke(app, ["optimal", str(folder), "--json"]).stdout)
    assert all(r["cached"] for r in again)
    assert known_optimal_length(folder / "p002.pddl") == shipped_length("p002.pddl")
    # An edited problem is another problem: its old length is not used.
    edited = folder / "p002.pddl"
    edited.write_text(edited.read_text().replace("(:goal", "; edited\n(:goal"))
    assert known_optimal_length(edited) is None


def test_a_problem_past_the_time_limit_says_so_and_is_kept_as_such(tmp_path):
    folder = folder_of(tmp_path)
    blocks = [f"b{i}" for i in range(22)]  # reversing a 22-block tower: far beyond a second of A*
    init = " ".join([f"(on {a} {b})" for a, b in zip(blocks, blocks[1:], strict=False)] + [f"(ontable {blocks[-1]})",
                                                                            f"(clear {blocks[0]})", "(handempty)"])
    goal = " ".join(f"(on {b} {a})" for a, b in zip(blocks, blocks[1:], strict=False))
    (folder / "tower.pddl").write_text(f"(define (problem tower) (:domain blocksworld) (:objects {' '.join(blocks)})"
                                       f" (:init {init}) (:goal (and {goal})))")
    out = runner.invoke(app, ["optimal", str(folder), "--time-limit", "1"])
    assert out.exit_code == 0, out.stderr
    assert "tower.pddl: no plan within 1 s" in out.stdout and "1 out of time" in out.stdout
    side = json.loads((folder / "qplan-optimal.json").read_text())
    assert [e["status"] for e in side["problems"].values()] == ["timeout"]
    assert "(cached)" in runner.invoke(app, ["optimal", str(folder), "--time-limit", "1"]).stdout


@pytest.mark.slow
def test_bench_optimal_fills_the_optimality_column(tmp_path):
    folder = folder_of(tmp_path, "p001.pddl")
    out = runner.invoke(app, ["bench", str(folder), "--planner", "bfs", "--budget", "200", "--optimal",
                              "--out", str(tmp_path / "run")])
    assert out.exit_code == 0, out.stderr
    row = json.loads((tmp_path / "run" / "results.jsonl").read_text().splitlines()[0])
    assert row["optimal_length"] == shipped_length("p001.pddl") and row["plan_length"] == row["optimal_length"]
    report = runner.invoke(app, ["report", str(tmp_path / "run"), "--format", "csv"])
    assert report.exit_code == 0, report.stderr
    head, values = report.stdout.splitlines()[:2]
    table = dict(zip(head.split(","), values.split(","), strict=True))
    assert float(table["optimality"]) == 1.0 and float(table["mean_world_s"]) > 0 and "mean_llm_s" in table
