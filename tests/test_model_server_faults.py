"""A model server that fails (errors, hangs, 429s, bad JSON, echoed keys), run for real against
an OpenAI-compatible server on 127.0.0.1 (tests/fault_server.py): infrastructure errors are
retried on resume, planning outcomes are not, nothing written holds the key."""

from __future__ import annotations

import json

import pytest

from qplan.bench.keys import latest_per_run
from tests.bench_helpers import problem_folder
from tests.fault_server import FaultServer
from tests.integrity_helpers import (
    P1,
    SECRET,
    assert_one_error_line,
    cli,
    files_holding,
    one_per_run,
    rows,
)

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

@pytest.mark.slow
def test_runs_that_failed_on_the_server_are_retried_on_resume(tmp_path, secret_env):
    folder = problem_folder(tmp_path, count=2)
    out = tmp_path / "run"
    # Two jobs: each failing run spends its four tries' backoff (about 8 s) beside the other.
    args = ["bench", folder, "--planner", "io", "--model", "openai/m", "--out", out, "--deadline", "30",
            "--timeout", "5", "--jobs", "2"]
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
