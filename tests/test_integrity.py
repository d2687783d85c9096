"""The bad-input and fault corpus of issue 11, run for real.

Every case asserts its exit code and a single ``qplan:`` line on stderr without a traceback;
the bench cases also assert exactly one result per planned run, that no process is left
behind (every descendant carries a tag in its environment, found through /proc), and that no
API key is in any file the run wrote. Model faults come from a real OpenAI-compatible HTTP
server on 127.0.0.1 (tests/fault_server.py).
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import sqlite3
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from qplan.bench.keys import latest_per_run, result_key
from qplan.bench.results import ResultsFile, iter_results
from qplan.bench.rundir import RunDirLock
from qplan.cli.main import app
from tests.bench_helpers import problem_folder
from tests.conftest import DOMAINS, ROOT
from tests.fault_server import FaultServer
from tests.integrity_helpers import (
    SECRET,
    assert_no_process_left,
    assert_one_error_line,
    files_holding,
    new_tag,
    on_a_full_disk,
    private_tmpfs_available,
    slow_problem,
    spawn,
    tagged,
    wait_until,
)

runner = CliRunner()
P1 = str(DOMAINS / "blocksworld" / "problems" / "p001.pddl")


def cli(*args: str):
    return runner.invoke(app, [str(a) for a in args])


def rows(out) -> list:
    return list(iter_results(out / "results.jsonl"))


def one_per_run(out, planned: int) -> None:
    found = rows(out)
    assert len(found) == planned, [r.problem for r in found]
    assert len({result_key(r) for r in found}) == planned


@pytest.fixture
def secret_env(monkeypatch):
    monkeypatch.setenv("OPENAI_API_KEY", SECRET)
    return SECRET


# -- 1, 3: one bench per folder; SIGTERM and kill -9 leave nothing running ------------------

def _slow_bench(tmp_path):
    folder = problem_folder(tmp_path, count=3)
    slow_problem(folder, "zslow1.pddl")
    slow_problem(folder, "zslow2.pddl")
    out = tmp_path / "run"
    args = ["bench", str(folder), "--planner", "classical:astar-blind", "--budget", "100000000",
            "--jobs", "2", "--deadline", "20", "--out", str(out)]
    return folder, out, args


def _wait_for_fast_downward(tag: str, out) -> None:
    assert wait_until(lambda: (out / "results.jsonl").exists()
                      and len((out / "results.jsonl").read_text().splitlines()) >= 3, 180), tagged(tag)
    assert wait_until(lambda: sum("downward" in cmd for _, cmd in tagged(tag)) >= 2, 60), tagged(tag)


@pytest.mark.slow
def test_kill_9_leaves_no_process_and_resume_gives_one_result_per_run(tmp_path, qplan_home):
    _, out, args = _slow_bench(tmp_path)
    tag = new_tag()
    proc = spawn(args, qplan_home, tag)
    try:
        _wait_for_fast_downward(tag, out)
        # A second bench on the folder in use is refused, and runs nothing.
        second = cli(*args)
        assert second.exit_code == 2
        assert_one_error_line(second.stderr, "in use by another qplan bench", f"process {proc.pid}")
        proc.kill()
        proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert_no_process_left(tag)  # pool workers, the resource tracker and Fast Downward included
    assert len(rows(out)) == 3

    tag2 = new_tag()
    resumed = spawn(args, qplan_home, tag2)  # the lock died with the killed bench
    _, stderr = resumed.communicate(timeout=300)
    # The two slow runs end at their deadline: infrastructure errors, to be retried next time.
    assert resumed.returncode == 1, stderr
    assert_one_error_line(stderr, "2 runs ended in an infrastructure error")
    one_per_run(out, 5)
    slow = [r for r in rows(out) if r.problem.endswith("zslow1.pddl") or r.problem.endswith("zslow2.pddl")]
    assert {r.failure_mode for r in slow} == {"deadline"}
    assert_no_process_left(tag2)


@pytest.mark.slow
def test_sigterm_behaves_like_ctrl_c_and_exits_143(tmp_path, qplan_home):
    _, out, args = _slow_bench(tmp_path)
    tag = new_tag()
    proc = spawn(args, qplan_home, tag)
    try:
        _wait_for_fast_downward(tag, out)
        proc.send_signal(signal.SIGTERM)
        _, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 143, stderr
    assert_one_error_line(stderr, "terminated", "rerun the same command to resume")
    assert ResultsFile(out / "results.jsonl").repair() == 0
    one_per_run(out, 3)
    assert json.loads((out / "run.json").read_text())["sessions"][-1]["ended"]
    assert_no_process_left(tag)
    # The lock went with it: the folder can be taken again at once.
    with RunDirLock(out):
        pass


def test_the_lock_is_refused_while_held_and_released_on_an_error(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "results.jsonl").symlink_to("/dev/full")
    with RunDirLock(out):
        refused = cli("bench", P1, "--planner", "bfs", "--out", out)
        assert refused.exit_code == 2
        assert_one_error_line(refused.stderr, "in use by another qplan bench", f"process {os.getpid()}")
    failed = cli("bench", P1, "--planner", "bfs", "--out", out)  # fails on the full file...
    assert failed.exit_code == 2 and "no space left" in failed.stderr
    with RunDirLock(out):  # ...and still lets go of the folder
        pass


# -- 2: duplicated input is one run -----------------------------------------------------------

def test_duplicated_input_is_collapsed_before_running(tmp_path, monkeypatch):
    folder = problem_folder(tmp_path, count=2)
    out = tmp_path / "run"
    p1 = folder / "p001.pddl"
    first = cli("bench", p1, p1, folder, "--planner", "bfs,bfs", "--seeds", "1,1", "--out", out)
    assert first.exit_code == 0, first.stderr
    one_per_run(out, 2)
    # The same problems by relative path from elsewhere: nothing to run again.
    monkeypatch.chdir(folder)
    again = cli("bench", "p001.pddl", "./p002.pddl", "--planner", "bfs", "--seeds", "1", "--out", out)
    assert again.exit_code == 0 and "nothing left to run: all 2 runs are already in" in again.stdout
    one_per_run(out, 2)
    report = json.loads(cli("report", out, out, "--format", "json").stdout)
    assert [r["runs"] for r in report["rows"]] == [2]


# -- 4: no key in any stored text -------------------------------------------------------------

def test_a_key_echoed_by_the_model_is_in_no_written_file(tmp_path, secret_env, qplan_home):
    folder = problem_folder(tmp_path, count=2)
    out = tmp_path / "run"
    with FaultServer("echo") as server:
        server.echo = SECRET
        result = cli("bench", folder, "--planner", "io,boomerang", "--model", "openai/echo", "--api-base",
                     server.url, "--out", out, "--cache", "on")
        assert result.exit_code == 0, result.stderr
        solved = cli("solve", P1, "--planner", "io", "--model", "openai/echo2", "--api-base", server.url,
                     "--trace", tmp_path / "solve.json", "--json")
        assert server.requests >= 5
    assert solved.exit_code in (0, 1), solved.stderr
    one_per_run(out, 4)
    log = cli("llm", "log", "--full", "--limit", "100")
    assert log.exit_code == 0 and "[redacted]" in log.stdout and SECRET not in log.stdout
    assert files_holding([out, qplan_home, tmp_path / "solve.json"]) == []
    assert "[redacted]" in (tmp_path / "solve.json").read_text()


# -- 5: infrastructure errors are retried on resume, planning outcomes are not ---------------

def test_runs_that_failed_on_the_server_are_retried_on_resume(tmp_path, secret_env):
    folder = problem_folder(tmp_path, count=2)
    out = tmp_path / "run"
    args = ["bench", folder, "--planner", "io", "--model", "openai/m", "--out", out, "--deadline", "30",
            "--timeout", "5"]
    with FaultServer("500") as server:
        failed = cli(*args, "--api-base", server.url)
        assert failed.exit_code == 1
        assert_one_error_line(failed.stderr, "2 runs ended in an infrastructure error", "rerun")
        assert {r.failure_mode for r in rows(out)} <= {"infrastructure", "deadline"}
        server.mode = "ok"
        skipped = cli(*args, "--api-base", server.url, "--no-retry-errors")
        assert skipped.exit_code == 0 and "nothing left to run: all 2 runs are already in" in skipped.stdout
        retried = cli(*args, "--api-base", server.url)
        assert retried.exit_code == 0 and "2 runs finished (0 already done)" in retried.stdout
    assert len(rows(out)) == 4  # the error rows stay; the later row of each run counts
    assert all(r.status != "error" for r in latest_per_run(rows(out)))
    assert [r["runs"] for r in json.loads(cli("report", out, "--format", "json").stdout)["rows"]] == [2]


def test_planning_outcomes_are_not_rerun(tmp_path, secret_env):
    folder = problem_folder(tmp_path, count=2)
    out = tmp_path / "run"
    with FaultServer("ok") as server:
        args = ["bench", folder, "--planner", "io", "--model", "openai/m", "--api-base", server.url, "--out", out,
                "--cache", "off"]
        assert cli(*args).exit_code == 0
        before = server.requests
        again = cli(*args)
        assert again.exit_code == 0 and "nothing left to run: all 2 runs are already in" in again.stdout
        assert server.requests == before


def test_a_401_stops_the_bench_and_solve_with_exit_2(tmp_path, secret_env):
    folder = problem_folder(tmp_path, count=3)
    out = tmp_path / "run"
    with FaultServer("401") as server:
        bench = cli("bench", folder, "--planner", "io", "--model", "openai/m", "--api-base", server.url, "--out", out)
        solve = cli("solve", P1, "--planner", "io", "--model", "openai/m", "--api-base", server.url)
        assert server.requests == 2  # not retried, and the bench stopped after the first refusal
    assert bench.exit_code == 2
    assert_one_error_line(bench.stderr, "stopped starting runs", "401")
    assert solve.exit_code == 2
    assert_one_error_line(solve.stderr, "AuthenticationError")


# -- 6: one budget per folder, judged from the results; report never pools budgets ----------

def test_a_resume_with_other_settings_is_refused_even_without_run_json(tmp_path):
    folder = problem_folder(tmp_path, count=2)
    out = tmp_path / "run"
    assert cli("bench", folder, "--planner", "bfs", "--out", out).exit_code == 0
    (out / "run.json").unlink()
    for extra, needle in ((["--budget", "10"], "budget=20"), (["--accounting", "strict"], "accounting='unique'"),
                          (["--max-steps", "5"], "max_steps=20")):
        refused = cli("bench", folder, "--planner", "bfs", "--out", out, *extra)
        assert refused.exit_code == 2
        assert_one_error_line(refused.stderr, needle, "use another --out")
    other = tmp_path / "run10"
    assert cli("bench", folder, "--planner", "bfs", "--out", other, "--budget", "10").exit_code == 0
    report = json.loads(cli("report", out, other, "--format", "json").stdout)["rows"]
    assert sorted((r["budget"], r["runs"]) for r in report) == [(10, 2), (20, 2)]


def test_a_resume_with_other_planner_options_is_refused(tmp_path):
    folder = problem_folder(tmp_path, count=1)
    out = tmp_path / "run"
    model = ["--model", "fake/x", "--cache", "off"]
    from qplan.llm.fake import scripted
    from tests.bench_helpers import plan_reply

    scripted("x").default = plan_reply
    assert cli("bench", folder, "--planner", "io", *model, "--out", out, "-o", "temperature=0").exit_code == 0
    (out / "run.json").unlink()
    refused = cli("bench", folder, "--planner", "io", *model, "--out", out, "-o", "temperature=1")
    assert refused.exit_code == 2
    assert_one_error_line(refused.stderr, "planner options", "use another --out")


# -- 7: solve --trace ------------------------------------------------------------------------

def test_solve_trace_to_an_unwritable_place_fails_before_any_call(tmp_path, secret_env):
    blocker = tmp_path / "a-file"
    blocker.write_text("x")
    with FaultServer("ok") as server:
        result = cli("solve", P1, "--planner", "io", "--model", "openai/m", "--api-base", server.url,
                     "--trace", blocker / "trace.json")
        assert server.requests == 0
    assert result.exit_code == 2
    assert_one_error_line(result.stderr, "--trace", "is a file")


def test_solve_prints_its_result_when_the_trace_write_fails_late(tmp_path):
    # /dev/full passes every check and refuses the write itself (ENOSPC).
    result = cli("solve", P1, "--planner", "bfs", "--trace", "/dev/full", "--json")
    assert result.exit_code == 2
    assert json.loads(result.stdout)["success"] is True
    assert_one_error_line(result.stderr, "could not write the trace", "/dev/full")


# -- 8: a hanging server: --timeout per call, --deadline per run, both recorded --------------

def test_a_hanging_server_is_bounded_by_timeout_and_deadline(tmp_path, secret_env):
    folder = problem_folder(tmp_path, count=1)
    out = tmp_path / "run"
    with FaultServer("hang") as server:
        result = cli("bench", folder, "--planner", "io", "--model", "openai/m", "--api-base", server.url,
                     "--out", out, "--timeout", "0.5", "--deadline", "3")
        assert 1 <= server.requests <= 4
    assert result.exit_code == 1
    assert_one_error_line(result.stderr, "infrastructure error")
    (row,) = rows(out)
    assert row.status == "error" and row.failure_mode in ("deadline", "infrastructure")
    manifest = json.loads((out / "run.json").read_text())
    assert manifest["timeout_s"] == 0.5 and manifest["deadline_s"] == 3
    (trace,) = (out / "traces").glob("*.json")
    config = json.loads(trace.read_text())["config"]
    assert config["timeout_s"] == 0.5 and config["deadline_s"] == 3


@pytest.mark.parametrize("mode", ["429-once", "badjson"])
def test_rate_limits_and_bad_json_end_in_a_result_not_a_crash(tmp_path, secret_env, mode):
    with FaultServer(mode) as server:
        result = cli("solve", P1, "--planner", "io", "--model", "openai/m", "--api-base", server.url,
                     "--deadline", "6", "--json")
    row = json.loads(result.stdout)
    if mode == "429-once":  # retried once, then answered
        assert server.requests == 2 and row["status"] != "error"
    else:
        assert result.exit_code == 1 and row["failure_mode"] in ("infrastructure", "deadline")
        assert_one_error_line(result.stderr, "not solved")


# -- 9: programming and format errors inside providers are final -----------------------------

def test_a_provider_bug_is_not_retried_and_is_one_line(tmp_path):
    from qplan.llm.fake import scripted

    model = scripted("broken")
    model.enqueue(lambda messages: None)  # a reply function that returns no text
    result = cli("solve", P1, "--planner", "io", "--model", "fake/broken", "--cache", "off", "--json")
    assert result.exit_code == 1 and len(model.history) == 1
    error = json.loads(result.stdout)["error"]
    assert "returned NoneType, not text" in error and "Traceback" not in error and "\n" not in error
    assert_one_error_line(result.stderr, "fake model returned NoneType")


def test_a_garbage_transcript_is_one_line(tmp_path):
    garbage = tmp_path / "t.jsonl"
    garbage.write_bytes(b"\xff\xfe\x00garbage\x9c")
    result = cli("solve", P1, "--planner", "io", "--model", f"replay/{garbage}", "--cache", "off", "--json")
    assert result.exit_code == 1
    error = json.loads(result.stdout)["error"]
    assert "cannot read transcript" in error and "Traceback" not in error
    assert_one_error_line(result.stderr, "cannot read transcript")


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


# -- 10, 11: tampered traces -----------------------------------------------------------------

@pytest.fixture
def saved_trace(tmp_path):
    path = tmp_path / "trace.json"
    assert cli("solve", P1, "--planner", "bfs", "--trace", path).exit_code == 0
    return path


def _tamper(path, change) -> None:
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


def _first_query(data):
    return next(e for e in data["events"] if e["kind"] == "query")


@pytest.mark.parametrize("change, needle", [
    (lambda d: _first_query(d)["query"].update(state_id=9999), "not in the trace"),
    (lambda d: d["config"].update(budget="twenty"), "config.budget"),
    (lambda d: d["config"].update(seed=None), "config.seed"),
    (lambda d: d["config"].update(accounting="lavish"), "config.accounting"),
])
@pytest.mark.parametrize("rerun", [False, True])
def test_a_tampered_trace_is_a_usage_error(saved_trace, change, needle, rerun):
    _tamper(saved_trace, change)
    result = cli("replay", saved_trace, *(["--rerun"] if rerun else []))
    assert result.exit_code == 2
    assert_one_error_line(result.stderr, needle)


def test_a_trace_pointing_at_another_file_is_refused_without_showing_it(saved_trace, tmp_path):
    private = tmp_path / "private.txt"
    private.write_text("root:x:0:0:SECRET-CONTENT-LINE\n(define (not a problem))\n")
    for target in (private, "/etc/passwd"):
        _tamper(saved_trace, lambda d, t=target: d["config"].update(problem_path=str(t)))
        result = cli("replay", saved_trace, "--rerun")
        assert result.exit_code == 2
        assert_one_error_line(result.stderr, "not a PDDL problem", "refusing")
        assert "SECRET-CONTENT-LINE" not in result.stderr + result.stdout and "root:" not in result.stderr


def test_a_tampered_wmq_count_is_not_reproduced(saved_trace):
    assert cli("replay", saved_trace, "--rerun").exit_code == 0
    data = json.loads(saved_trace.read_text())
    queries = [e for e in data["events"] if e["kind"] == "query"]
    queries[len(queries) // 2]["wmq_after"] += 1
    saved_trace.write_text(json.dumps(data))
    result = cli("replay", saved_trace, "--rerun")
    assert result.exit_code == 1
    assert_one_error_line(result.stderr, "does not reproduce", "WMQ")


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


def test_workers_survive_nothing_after_a_normal_bench(tmp_path, qplan_home):
    folder = problem_folder(tmp_path, count=2)
    tag = new_tag()
    proc = spawn(["bench", str(folder), "--planner", "classical", "--jobs", "2", "--out", str(tmp_path / "run")],
                 qplan_home, tag)
    _, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 0, stderr
    assert_no_process_left(tag)
    shutil.rmtree(tmp_path / "run")
