"""``qplan bench --executor ray`` against a real Ray cluster on 127.0.0.1 (2 CPUs).

The head node is the session's ``ray_cluster`` (tests/conftest.py: ``ray start --head
--block`` on free ports, stopped when the pytest process ends). The Ctrl-C test's bench
connects to it through ``--ray-address`` from a fresh ``qplan bench`` process, as a user's
would; the in-process benches share one connection that the CLI then uses as it is (Ray
starts worker processes per driver, and each new one imports qplan, pddlgym and litellm:
reusing them keeps the module fast). The workers' scripted model is steered through
``tests.ray_helpers``.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import pytest
from typer.testing import CliRunner

from qplan.bench.keys import result_key
from qplan.bench.results import ResultsFile, iter_results
from qplan.cli.main import app
from qplan.llm.store import Store
from tests import ray_helpers
from tests.bench_helpers import problem_folder
from tests.conftest import ctrl_c_works
from tests.test_bench import comparable

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.slow  # a Ray head for the module, Ray workers per driver
RAY = Path(sys.executable).parent / "ray"
runner = CliRunner()


@dataclass
class Cluster:
    address: str
    env: dict[str, str]  # what a driver process needs to join it
    control: Path  # read by the workers' scripted model (tests.ray_helpers)


@pytest.fixture(scope="module")
def cluster(ray_cluster):
    control = ray_cluster.temp / "control"
    control.mkdir(exist_ok=True)
    return Cluster(address=ray_cluster.address, control=control,
                   env={"RAY_AUTH_TOKEN": ray_cluster.token, "PYTHONPATH": str(ROOT),
                        "QPLAN_TEST_CONTROL": str(control)})


@pytest.fixture
def driver(cluster, monkeypatch):
    """This process as a driver of the cluster, with the workers' controls cleared."""
    for name, value in cluster.env.items():
        monkeypatch.setenv(name, value)
    for path in cluster.control.iterdir():
        path.unlink()
    ray_helpers.setup_workers()  # the local executor's runs use the same scripted model
    yield cluster
    for path in cluster.control.iterdir():
        path.unlink()


@pytest.fixture(scope="module")
def connection(cluster):
    """One connection for the module's in-process benches, which the CLI then uses as it is."""
    import ray

    saved = os.environ.get("RAY_AUTH_TOKEN")
    os.environ["RAY_AUTH_TOKEN"] = cluster.env["RAY_AUTH_TOKEN"]
    ray.init(address=cluster.address, log_to_driver=False, logging_level="ERROR",
             runtime_env={**ray_helpers.runtime_env(), "env_vars": {"QPLAN_TEST_CONTROL": str(cluster.control)}})
    yield cluster
    ray.shutdown()
    if saved is None:
        os.environ.pop("RAY_AUTH_TOKEN", None)
    else:
        os.environ["RAY_AUTH_TOKEN"] = saved


def ray_args(cluster: Cluster, *extra: str) -> list[str]:
    return ["--executor", "ray", "--ray-address", cluster.address,
            "--ray-runtime-env", json.dumps(ray_helpers.runtime_env()), *extra]


def keys(path: Path) -> list[str]:
    return [result_key(r) for r in iter_results(path)]


def test_ray_bench_gives_the_local_results_and_one_call_log(tmp_path, driver, connection):
    folder = problem_folder(tmp_path, count=2)
    common = ["bench", str(folder), "--planner", "classical,bfs,io,boomerang", "--model", ray_helpers.MODEL,
              "--max-steps", "3", "--seeds", "1", "--cache", "off"]
    local = runner.invoke(app, [*common, "--out", str(tmp_path / "local"), "--jobs", "2"])
    assert local.exit_code == 0, local.stderr
    logged_locally = len(Store().calls(limit=10**6))
    remote = runner.invoke(app, [*common, "--out", str(tmp_path / "ray"), *ray_args(driver)])
    assert remote.exit_code == 0, remote.stderr
    assert "8 runs finished" in remote.stdout
    one, other = comparable(tmp_path / "local" / "results.jsonl"), comparable(tmp_path / "ray" / "results.jsonl")
    assert len(one) == 8 and one == other
    names = sorted(p.name for p in (tmp_path / "ray" / "traces").glob("*.json"))
    assert names == sorted(p.name for p in (tmp_path / "local" / "traces").glob("*.json")) and len(names) == 8
    # Traces name the driver's files, not the worker's scratch copies.
    trace = json.loads(next((tmp_path / "ray" / "traces").glob("boomerang-*p001-s1-*.json")).read_text())
    assert trace["config"]["problem_path"] == str(folder / "p001.pddl")
    # Every model call the workers made is in this process's store: one log for the bench.
    rows = list(iter_results(tmp_path / "ray" / "results.jsonl"))
    calls = Store().calls(limit=10**6)
    assert len(calls) - logged_locally == sum(r.llm_calls for r in rows) > 0
    assert trace["run_id"] in {c.run_id for c in calls[: len(calls) - logged_locally]}


def test_a_cached_rerun_through_ray_with_cache_only_calls_no_model(tmp_path, driver, connection):
    folder = problem_folder(tmp_path, count=2)
    common = ["bench", str(folder), "--planner", "io,boomerang", "--model", ray_helpers.MODEL, "--max-steps", "3",
              *ray_args(driver)]
    first = runner.invoke(app, [*common, "--out", str(tmp_path / "first")])
    assert first.exit_code == 0, first.stderr
    before = Store().calls(limit=10**6)
    assert before and not any(c.cached for c in before)
    # Any model call now kills its worker: a run can only end through the cache.
    (driver.control / "die").write_text("")
    again = runner.invoke(app, [*common, "--out", str(tmp_path / "again"), "--cache", "only", "--retries", "0"])
    assert again.exit_code == 0, again.stderr
    assert comparable(tmp_path / "first" / "results.jsonl") == comparable(tmp_path / "again" / "results.jsonl")
    after = Store().calls(limit=10**6)
    new = after[: len(after) - len(before)]
    assert len(new) == len(before) and all(c.cached and c.error is None for c in new)
    assert sum(not c.cached for c in after) == len(before)  # no model call was added


def test_a_run_whose_worker_keeps_dying_is_an_infrastructure_error_retried_on_resume(tmp_path, driver,
                                                                                        connection):
    folder = problem_folder(tmp_path, count=1)
    (driver.control / "die").write_text("")
    out = tmp_path / "run"
    args = ["bench", str(folder), "--planner", "io,classical", "--model", ray_helpers.MODEL, "--out", str(out),
            *ray_args(driver, "--retries", "1")]
    failed = runner.invoke(app, args)
    assert failed.exit_code == 1 and "1 runs failed on the cluster" in failed.stderr
    assert "rerun the same command to retry them" in failed.stderr and "Traceback" not in failed.stderr
    assert [r.planner for r in iter_results(out / "results.jsonl")] == ["classical"]
    [infra] = [json.loads(line) for line in (out / "infra_errors.jsonl").read_text().splitlines()]
    assert infra["planner"] == "io" and infra["attempts"] == 2 and "died" in infra["error"].lower()
    (driver.control / "die").unlink()
    resumed = runner.invoke(app, args)
    assert resumed.exit_code == 0, resumed.stderr
    assert "1 run finished (1 already done)" in resumed.stdout
    assert sorted(r.planner for r in iter_results(out / "results.jsonl")) == ["classical", "io"]


def _busy_workers() -> list[int]:
    out = subprocess.run(["ps", "-eo", "pid,args"], capture_output=True, text=True).stdout
    return [int(line.split()[0]) for line in out.splitlines() if line.split()[1:2] == ["ray::qplan-run"]]


def test_a_worker_killed_mid_bench_is_retried_and_every_run_lands_once(tmp_path, driver, connection):
    folder = problem_folder(tmp_path, count=6)
    out = tmp_path / "run"
    results = out / "results.jsonl"
    (driver.control / "latency").write_text("0.5")
    killed: list[int] = []

    def kill_one_busy_worker():
        deadline = time.time() + 120
        while time.time() < deadline and not (results.exists() and results.read_text()):
            time.sleep(0.02)
        while time.time() < deadline and not killed:
            busy = _busy_workers()
            if busy:
                os.kill(busy[0], signal.SIGKILL)  # a worker of this bench, in the middle of a run
                killed.append(busy[0])
            time.sleep(0.02)

    killer = threading.Thread(target=kill_one_busy_worker, daemon=True)
    killer.start()
    result = runner.invoke(app, ["bench", str(folder), "--planner", "io", "--model", ray_helpers.MODEL,
                                 "--out", str(out), "--cache", "off", "--jobs", "2", *ray_args(driver)])
    killer.join(timeout=5)
    assert killed, "no worker was running a run to kill"
    assert result.exit_code == 0, result.stderr
    assert "6 runs finished" in result.stdout
    found = keys(results)
    assert len(found) == 6 and len(set(found)) == 6
    assert not (out / "infra_errors.jsonl").exists()


@pytest.mark.slow
def test_ctrl_c_through_ray_keeps_finished_runs_and_resumes(tmp_path, driver):
    folder = problem_folder(tmp_path, count=8)
    out = tmp_path / "run"
    results = out / "results.jsonl"
    (driver.control / "latency").write_text("0.4")
    args = ["bench", str(folder), "--planner", "io", "--model", ray_helpers.MODEL, "--out", str(out),
            "--cache", "off", "--jobs", "2", *ray_args(driver)]
    proc = subprocess.Popen([sys.executable, "-m", "qplan", *args], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env={**os.environ, **driver.env},
                            preexec_fn=ctrl_c_works)
    deadline = time.time() + 120
    while time.time() < deadline and proc.poll() is None and not (
            results.exists() and len(results.read_text().splitlines()) >= 2):
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    assert "rerun the same command to resume" in stderr and "Traceback" not in stderr
    kept = keys(results)
    assert 2 <= len(kept) < 8
    assert ResultsFile(results).repair() == 0
    assert json.loads((out / "run.json").read_text())["sessions"][-1]["ended"]
    (driver.control / "latency").unlink()
    resumed = runner.invoke(app, args)
    assert resumed.exit_code == 0, resumed.stderr
    left = 8 - len(kept)
    assert f"{left} {'run' if left == 1 else 'runs'} finished ({len(kept)} already done)" in resumed.stdout
    found = keys(results)
    assert len(found) == 8 and len(set(found)) == 8 and found[: len(kept)] == kept


def test_concurrency_holds_across_workers_through_one_limiter(tmp_path, driver, connection):
    (driver.control / "latency").write_text("0.3")
    folder = problem_folder(tmp_path, count=4)
    result = runner.invoke(app, ["bench", str(folder), "--planner", "io", "--model", ray_helpers.MODEL,
                                 "--out", str(tmp_path / "run"), "--cache", "off", "--jobs", "4",
                                 "--concurrency", "1", *ray_args(driver)])
    assert result.exit_code == 0, result.stderr
    calls = [c for c in Store().calls(limit=100) if not c.cached]
    assert len(calls) == 4 and len({c.run_id for c in calls}) == 4
    # A call is logged as it ends; with one slot, none starts before the one before it ended.
    spans = sorted((c.at - c.latency_s, c.at) for c in calls)
    assert all(later[0] >= earlier[1] - 0.05 for earlier, later in zip(spans, spans[1:], strict=False)), spans


def test_local_and_ray_give_identical_rows_through_the_one_driver_and_launch_every_run(tmp_path, driver,
                                                                                     connection):
    from qplan.bench.driver import Bench
    from qplan.bench.plan import BenchConfig

    folder = problem_folder(tmp_path, count=2)
    rows, launched = {}, {}
    for name in ("local", "ray"):
        config = BenchConfig(problems=[str(folder)], planners=["classical", "bfs", "io"], model=ray_helpers.MODEL,
                             out=tmp_path / name, cache="off", executor=name, jobs=2,
                             ray_runtime_env=ray_helpers.runtime_env() if name == "ray" else None)
        launched[name] = []
        outcome = Bench(config).run(on_launch=launched[name].append)
        assert outcome.tally.done == 6 and not outcome.infra_errors
        rows[name] = comparable(tmp_path / name / "results.jsonl")
    assert rows["local"] == rows["ray"] and len(rows["local"]) == 6
    assert [s.key for s in launched["local"]] == [s.key for s in launched["ray"]] and len(launched["ray"]) == 6
