"""A world model over HTTP: the same results as in-process, and every fault one clear line."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from qplan.bench.results import iter_results
from qplan.cli.main import app
from tests.conftest import DOMAINS
from tests.planner_helpers import PROBLEM
from tests.served_helpers import TOKEN, env, serving
from tests.world_fault_server import WorldFaultServer

pytest.importorskip("fastapi", reason="the served world needs the serve extra (make install installs it)")
runner = CliRunner()
OUTCOME = ("problem", "domain", "planner", "success", "status", "plan", "wmq", "plan_length", "optimal_length",
           "invalid_queries", "repeated_queries", "steps", "failure_mode")


def small(tmp_path: Path) -> Path:
    (tmp_path / "domain.pddl").write_text((DOMAINS / "blocksworld" / "domain.pddl").read_text())
    path = tmp_path / "small.pddl"
    path.write_text(PROBLEM)
    return path


def solve_json(*args: str, **extra: str) -> tuple[int, dict | None, str]:
    """``qplan solve ... --json`` in this process, with the token set and ``extra`` variables."""
    done = runner.invoke(app, ["solve", *args, "--json"], env={"QPLAN_WORLD_TOKEN": TOKEN, **extra})
    row = json.loads(done.stdout) if done.stdout.strip() else None
    return done.exit_code, row, done.stderr.strip()


@pytest.fixture
def token(monkeypatch):
    monkeypatch.setenv("QPLAN_WORLD_TOKEN", TOKEN)
    return TOKEN


@pytest.fixture(scope="module")
def shared(tmp_path_factory):
    """One ``serve-world`` of the small problem for the tests that only plan against it (a server
    process costs seconds of imports); returns the problem file and the server."""
    folder = tmp_path_factory.mktemp("served")
    problem = small(folder)
    with serving(problem, extra_env={"QPLAN_HOME": str(folder / "home")}) as served:
        yield problem, served


@pytest.mark.slow  # starts a server process (seconds of imports)
def test_a_served_world_gives_the_in_process_results_and_times_every_query(shared, token):
    from qplan.api import solve_with_trace

    problem, served = shared
    local = solve_with_trace(problem, "bfs", budget=None)
    remote, trace = solve_with_trace(served.url, "bfs", budget=None)
    code, row, err = solve_json(served.url, "--planner", "bfs", "--budget", "200")
    assert {k: getattr(remote, k) for k in OUTCOME} == {k: getattr(local[0], k) for k in OUTCOME}
    assert remote.success and remote.wmq > 4 and remote.world_model == "served"
    charged = [e for e in trace.queries() if not e.response.cached]
    assert charged and all(e.latency_s is not None and e.latency_s > 0 for e in charged)
    assert remote.world_s >= sum(e.latency_s for e in charged) > 0 and remote.llm_s == 0
    assert code == 0 and row["plan"] == local[0].plan and row["world_s"] > 0, err


@pytest.mark.slow  # starts a server process (seconds of imports)
def test_an_llm_planner_reads_descriptions_over_http_and_plans_the_same(shared, token):
    from qplan.api import solve
    from qplan.llm.fake import scripted
    from tests.planner_helpers import PLAN

    problem, served = shared
    scripted("served").default = "Action Sequence: " + ", ".join(PLAN)
    local = solve(problem, "boomerang", model="fake/served", cache="off")
    remote = solve(served.url, "boomerang", model="fake/served", cache="off")
    prompts = scripted("served").prompts
    assert len(prompts) == 2 and prompts[0] == prompts[1]  # the served descriptions read the same
    assert {k: getattr(remote, k) for k in OUTCOME if k != "planner"} == \
        {k: getattr(local, k) for k in OUTCOME if k != "planner"}
    assert remote.success and remote.wmq == len(PLAN) and remote.llm_s is not None


@pytest.mark.slow  # starts a server process (seconds of imports)
def test_bench_on_a_url_runs_and_resumes(tmp_path, shared, token):
    _, served = shared
    args = ["bench", served.url, "--planner", "bfs", "--seeds", "0,1", "--budget", "200",
            "--out", str(tmp_path / "run")]
    first = runner.invoke(app, args)
    again = runner.invoke(app, args)
    assert first.exit_code == 0, first.stderr
    rows = list(iter_results(tmp_path / "run" / "results.jsonl"))
    assert len(rows) == 2 and all(r.success and r.world_s > 0 for r in rows)
    assert rows[0].problem_path == served.url
    assert "nothing left to run" in again.stdout


def test_the_server_refuses_to_start_without_a_token(tmp_path):
    done = runner.invoke(app, ["serve-world", str(small(tmp_path)), "--port", "0"], env={"QPLAN_WORLD_TOKEN": None})
    assert done.exit_code == 2
    assert done.stderr.strip().splitlines() == [done.stderr.strip()] and "QPLAN_WORLD_TOKEN" in done.stderr


@pytest.mark.slow  # starts a server process (seconds of imports)
def test_a_wrong_token_is_refused_in_one_line(shared):
    _, served = shared
    code, row, err = solve_json(served.url, "--planner", "bfs", QPLAN_WORLD_TOKEN="not-the-token")
    missing = runner.invoke(app, ["solve", served.url], env={"QPLAN_WORLD_TOKEN": None})
    assert code == 2 and row is None and len(err.splitlines()) == 1 and "refused the token" in err
    assert missing.exit_code == 2 and "QPLAN_WORLD_TOKEN" in missing.stderr


@pytest.mark.slow  # starts a server process (seconds of imports)
def test_a_slow_server_past_the_timeout_is_an_infrastructure_error(tmp_path):
    with serving(small(tmp_path), "--delay", "3") as served:
        started = time.monotonic()
        code, row, err = solve_json(served.url, "--planner", "bfs", QPLAN_WORLD_TIMEOUT="0.3",
                                    QPLAN_WORLD_RETRIES="1")
    assert code == 1 and len(err.splitlines()) == 1 and "no answer within 0.3 s" in err and "2 tries" in err
    assert row["status"] == "error" and row["failure_mode"] == "infrastructure"
    assert time.monotonic() - started < 60


@pytest.mark.parametrize("mode,says", [("badjson", "a reply that is not JSON"),
                                       ("unknown", "does not know the state"),
                                       ("500", "server error 500")])
def test_a_misbehaving_server_ends_the_run_in_one_clear_line(mode, says, token):
    from qplan.api import solve

    with WorldFaultServer(token, mode) as server:
        result = solve(server.url, "bfs", budget=None)
        out = runner.invoke(app, ["solve", server.url, "--planner", "bfs"])
    assert result.status == "error" and result.failure_mode == "infrastructure" and says in result.error
    assert out.exit_code == 1 and out.stderr.count("\n") == 1 and says in out.stderr
    if mode == "unknown":  # a lost state is not retried: the server will not learn it again
        assert server.steps == 2
    else:
        assert server.steps == 2 * 3  # two runs, each one try and two retries


def test_the_fault_server_itself_serves_a_solvable_world(token):
    from qplan.api import solve

    with WorldFaultServer(token, "ok") as server:
        result = solve(server.url, "bfs", budget=None)
    assert result.success and result.plan == ["inc()"] * 3 and result.optimal_length == 3


@pytest.mark.slow
def test_a_server_killed_mid_bench_loses_nothing_and_resume_completes(tmp_path):
    problem = small(tmp_path)
    out = tmp_path / "run"
    with serving(problem, "--delay", "0.03") as served:
        port = served.port
        args = [sys.executable, "-m", "qplan", "bench", served.url, "--planner", "bfs", "--seeds", "0,1,2,3,4,5",
                "--budget", "200", "--out", str(out)]
        bench = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                 env=env(QPLAN_WORLD_RETRIES="1"))
        results = out / "results.jsonl"
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and not (results.is_file() and results.read_text().count("\n") >= 1):
            time.sleep(0.05)
        served.kill()
        stdout, stderr = bench.communicate(timeout=120)
    assert bench.returncode == 1, stderr
    errors = [line for line in stderr.splitlines() if line.startswith("qplan:")]  # the rest is progress
    assert len(errors) == 1 and "world server" in errors[0] and "Traceback" not in stderr, stderr
    kept = list(iter_results(results))
    # Runs that met the dead server are infrastructure errors, retried on resume; none is lost.
    solved = [r for r in kept if r.success]
    assert 1 <= len(solved) < 6 and all(r.failure_mode == "infrastructure" for r in kept if not r.success)
    with serving(problem, port=port):  # the resume need not be a process of its own: in this one
        resumed = runner.invoke(app, args[3:], env={"QPLAN_WORLD_TOKEN": TOKEN})
    assert resumed.exit_code == 0, resumed.stderr
    from qplan.bench.keys import latest_per_run

    final = latest_per_run(iter_results(results))
    assert len(final) == 6 and all(r.success for r in final)
    assert len(list(iter_results(results))) >= len(kept)  # what was there is still there
