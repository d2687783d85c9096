"""Bad input and user-side conditions: exit 2 with one line, nothing half-written."""

from __future__ import annotations

import json
import os
import sqlite3
import subprocess
import sys

import pytest

from tests.bench_helpers import problem_folder
from tests.conftest import DOMAINS, ROOT
from tests.fault_server import FaultServer
from tests.integrity_helpers import (
    P1,
    SECRET,
    assert_one_error_line,
    cli,
    on_a_full_disk,
    one_per_run,
    private_tmpfs_available,
    rows,
    slow_problem,
)

# -- 10: user-side conditions are exit 2 with one line ---------------------------------------

def test_a_damaged_cache_is_named_with_how_to_reset_it(qplan_home):
    (qplan_home / "llm.sqlite3").write_bytes(b"this is not a database at all" * 100)
    for args in (["llm", "log"], ["llm", "stats"], ["llm", "ask", "fake/x", "hi"]):
        result = cli(*args)
        assert result.exit_code == 2, args
        assert_one_error_line(result.stderr, str(qplan_home / "llm.sqlite3"), "move it away")
    with pytest.raises(sqlite3.DatabaseError):  # the file really is unreadable
        sqlite3.connect(qplan_home / "llm.sqlite3").execute("SELECT 1 FROM cache").fetchall()


@pytest.mark.skipif(not private_tmpfs_available(), reason="needs root and unshare to mount a private 64 kB "
                    "tmpfs; test_a_full_disk_is_never_called_damage covers the message with a simulated error")
@pytest.mark.slow
def test_a_full_disk_under_qplan_home_does_not_call_the_cache_damaged(tmp_path):
    disk = tmp_path / "disk"
    disk.mkdir()
    with FaultServer("ok") as server:
        ask = f"'{sys.executable}' -m qplan llm ask openai/m --api-base {server.url}"
        env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin", "HOME": str(tmp_path), "OPENAI_API_KEY": SECRET,
               "QPLAN_HOME": str(disk / "home"), "SETUP": f"{ask} hi >/dev/null"}
        done = on_a_full_disk(disk, f"{ask} 'another prompt'; echo rc=$?; ls -l '{disk}/home/llm.sqlite3'", env)
    assert "rc=2" in done.stdout, done.stdout + done.stderr
    assert_one_error_line(done.stderr, "disk is full", "not damaged")
    assert "delete" not in done.stderr and "llm.sqlite3" in done.stdout  # the cache is still there


def test_a_full_disk_is_never_called_damage(tmp_path):
    from qplan.llm.store import damaged

    for reason in ("database or disk is full", "disk I/O error"):
        message = str(damaged(tmp_path / "llm.sqlite3", sqlite3.OperationalError(reason)))
        assert "delete" not in message and "damaged or not" not in message, message


def test_a_damaged_cache_stops_a_bench_before_any_run(tmp_path, qplan_home):
    (qplan_home / "llm.sqlite3").write_bytes(b"garbage" * 1000)
    out = tmp_path / "run"
    result = cli("bench", problem_folder(tmp_path, count=1), "--planner", "io", "--model", "fake/x", "--out", out)
    assert result.exit_code == 2
    assert_one_error_line(result.stderr, "llm.sqlite3", "damaged")
    assert not (out / "results.jsonl").exists()


def test_an_unwritable_home_is_a_usage_error(tmp_path, monkeypatch):
    monkeypatch.setenv("QPLAN_HOME", "/dev/full/qplan")
    result = cli("llm", "ask", "fake/x", "hi")
    assert result.exit_code == 2
    assert_one_error_line(result.stderr, "/dev/full/qplan", "set QPLAN_HOME")


def test_out_being_a_file_is_a_usage_error(tmp_path):
    out = tmp_path / "out"
    out.write_text("not a folder")
    result = cli("bench", P1, "--planner", "bfs", "--out", out)
    assert result.exit_code == 2
    assert_one_error_line(result.stderr, "is a file, not a folder")


def test_a_full_out_is_a_usage_error_that_keeps_what_it_can(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "results.jsonl").symlink_to("/dev/full")  # every append fails with ENOSPC
    result = cli("bench", P1, "--planner", "bfs", "--out", out)
    assert result.exit_code == 2
    assert_one_error_line(result.stderr, "no space left", "rerun the same command")


@pytest.fixture
def read_only_dir(tmp_path):
    """A folder no write reaches: a read-only tmpfs as root, a mode-0555 folder otherwise."""
    folder = tmp_path / "ro"
    folder.mkdir()
    if os.geteuid() == 0:
        subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=64k", "tmpfs", str(folder)], check=True)
        yield folder
        subprocess.run(["umount", str(folder)], check=True)
    else:
        folder.chmod(0o555)
        yield folder
        folder.chmod(0o755)


def test_a_read_only_out_is_a_usage_error(read_only_dir):
    result = cli("bench", P1, "--planner", "bfs", "--out", read_only_dir / "run")
    assert result.exit_code == 2
    assert_one_error_line(result.stderr, "cannot write to", "writable --out")


def test_a_run_json_holding_a_list_is_a_usage_error(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "run.json").write_text("[1, 2, 3]\n")
    result = cli("bench", P1, "--planner", "bfs", "--out", out)
    assert result.exit_code == 2
    assert_one_error_line(result.stderr, "run.json is damaged", "list")


# -- 12: the smaller items -------------------------------------------------------------------

def test_unknown_planner_options_and_cache_modes_are_usage_errors(tmp_path):
    for args, needles in (
        (["solve", P1, "--planner", "classical", "-o", "speed=3"], ["'speed'", "valid: time_limit"]),
        (["solve", P1, "--planner", "bfs", "-o", "k=3"], ["'k'", "takes no options"]),
        (["solve", P1, "--planner", "toi-bfs", "--model", "fake/x", "-o", "kk=3"], ["'kk'", "beam", "k,"]),
        (["bench", P1, "--planner", "io,classical", "--model", "fake/x", "-o", "beam=2", "--out", tmp_path / "r"],
         ["'beam'", "temperature"]),
        (["solve", P1, "--planner", "classical", "--cache", "onn"], ["cache mode 'onn'", "on, off, only"]),
    ):
        result = cli(*args)
        assert result.exit_code == 2, args
        assert_one_error_line(result.stderr, *needles)
        assert len(result.stderr.strip().splitlines()) == 1


def test_a_plan_file_with_a_byte_order_mark_is_read(tmp_path):
    plan = tmp_path / "plan.txt"
    plan.write_bytes("\ufeff(unstack c a)\n(put-down c)\n(pick-up b)\n(stack b c)\n(pick-up a)\n(stack a b)\n"
                     .encode("utf-8"))
    domain = DOMAINS / "blocksworld" / "domain.pddl"
    problem = tmp_path / "p.pddl"
    problem.write_text("(define (problem p) (:domain blocksworld) (:objects a b c) (:init (on c a) (ontable a)"
                       " (ontable b) (clear c) (clear b) (handempty)) (:goal (and (on a b) (on b c))))")
    result = cli("validate", domain, problem, plan, "--val")
    assert result.exit_code == 0, result.stderr
    assert "valid" in result.stdout and "agrees" in result.stdout


def test_control_characters_from_files_are_escaped(tmp_path):
    plan = tmp_path / "plan.txt"
    plan.write_text("(pick-up \x1b[31mred\x1b[0m)\n")
    result = cli("validate", DOMAINS / "blocksworld" / "domain.pddl", P1, plan)
    assert result.exit_code == 1
    assert "\x1b" not in result.stdout + result.stderr and "\\x1b" in result.stdout + result.stderr
    bad = tmp_path / "bad.pddl"
    bad.write_text("(define (problem \x07\x1b]0;pwned\x07) (:domain")
    result = cli("solve", bad, "--planner", "bfs", "--domain", DOMAINS / "blocksworld" / "domain.pddl")
    assert result.exit_code == 2
    assert "\x1b" not in result.stderr and "\x07" not in result.stderr


@pytest.mark.parametrize("planner", ["classical", "classical:astar-lmcut", "bfs"])
def test_an_empty_goal_is_solved_with_no_query(tmp_path, planner):
    problem = tmp_path / "empty.pddl"
    problem.write_text("(define (problem empty) (:domain blocksworld) (:objects a b) (:init (ontable a) (ontable b)"
                       " (clear a) (clear b) (handempty)) (:goal (and)))")
    result = cli("solve", problem, "--planner", planner, "--domain", DOMAINS / "blocksworld" / "domain.pddl", "--json")
    assert result.exit_code == 0, result.stderr
    row = json.loads(result.stdout)
    assert row["success"] and row["wmq"] == 0 and row["plan"] == []


@pytest.mark.slow
def test_fast_downward_is_stopped_by_the_budget(tmp_path):
    from qplan.bench.run import RunOptions, run_planner
    from qplan.domains.load import load_problem

    problem = slow_problem(tmp_path, blocks=12)
    result, _ = run_planner(load_problem(problem), "classical:astar-blind", RunOptions(budget=50))
    assert result.status == "budget_exhausted" and not result.success and result.plan == []
    assert result.wmq > 50
    # Its own time limit stops it when no budget does (-o time_limit=...).
    result, _ = run_planner(load_problem(problem), "classical:astar-blind",
                            RunOptions(budget=None, planner_options={"time_limit": "2"}))
    assert result.status == "error" and "time limit of 2 s" in (result.error or "")


def test_a_last_line_complete_but_for_its_newline_is_kept(tmp_path):
    folder = problem_folder(tmp_path, count=2)
    out = tmp_path / "run"
    args = ["bench", folder, "--planner", "bfs", "--out", out]
    assert cli(*args).exit_code == 0
    path = out / "results.jsonl"
    path.write_text(path.read_text().rstrip("\n"))
    again = cli(*args)
    assert again.exit_code == 0 and "nothing left to run: all 2 runs are already in" in again.stdout
    assert path.read_text().endswith("\n")
    one_per_run(out, 2)


# -- the cases that already passed stay passing ----------------------------------------------

def test_malformed_inputs_are_one_line_usage_errors(tmp_path):
    domain = DOMAINS / "blocksworld" / "domain.pddl"
    broken = tmp_path / "broken.pddl"
    broken.write_text("(define (problem x) (:domain blocksworld) (:objects a) (:init (ontable a)")
    plan = tmp_path / "plan.txt"
    plan.write_text("pick-up(a\n")
    missing = tmp_path / "missing.pddl"
    for args in (["solve", broken, "--planner", "bfs", "--domain", domain],
                 ["solve", missing, "--planner", "bfs"],
                 ["bench", broken, "--planner", "bfs", "--domain", domain, "--out", tmp_path / "r"],
                 ["validate", domain, P1, tmp_path / "no-plan.txt"],
                 ["solve", P1, "--planner", "nope"],
                 ["bench", P1, "--planner", "bfs", "--seeds", "x", "--out", tmp_path / "r2"]):
        result = cli(*args)
        assert result.exit_code == 2, args
        assert_one_error_line(result.stderr)
        assert len(result.stderr.strip().splitlines()) == 1


def test_unreadable_model_replies_end_the_run_not_the_command(tmp_path):
    from qplan.llm.fake import scripted

    scripted("mumble").default = "I would rather not say."
    out = tmp_path / "run"
    result = cli("bench", problem_folder(tmp_path, count=2), "--planner", "io,boomerang", "--model", "fake/mumble",
                 "--out", out, "--cache", "off")
    assert result.exit_code == 0, result.stderr
    one_per_run(out, 4)
    assert all(not r.success and r.status != "error" for r in rows(out))
