"""Running a Ray bench as a user would and judging how it stopped: for tests/e2e/test_ray_faults.py,
tests/e2e/test_ray_cluster_stop.py, tests/e2e/test_ray_not_a_cluster.py and benchmarks/ray_faults.py."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

from qplan.bench.keys import result_key
from qplan.bench.results import ResultsFile, iter_results
from tests import ray_helpers
from tests.conftest import ctrl_c_works

ROOT = Path(__file__).resolve().parents[1]


def keys(path: Path) -> list[str]:
    return [result_key(r) for r in iter_results(path)] if path.exists() else []


def bench_args(folder: Path, out: Path, address: str) -> list[str]:
    return ["bench", str(folder), "--planner", "io,classical", "--model", ray_helpers.MODEL, "--out", str(out),
            "--cache", "off", "--jobs", "2", "--executor", "ray", "--ray-address", address,
            "--ray-runtime-env", json.dumps(ray_helpers.runtime_env())]


def start(args: list[str], env: dict) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "qplan", *args], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env={**os.environ, **env}, preexec_fn=ctrl_c_works)


def finish(args: list[str], env: dict) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "qplan", *args], cwd=ROOT, capture_output=True, text=True,
                          env={**os.environ, **env}, timeout=600)


def kept_count(stderr: str) -> int:
    found = re.search(r"(\d+) finished runs? kept", stderr)
    assert found, stderr
    return int(found.group(1))


def assert_clean_stop(stderr: str, out: Path) -> None:
    """One qplan line, the last, naming the fault and how to resume; the folder left whole."""
    # Without a terminal, progress lines go to stderr too; the fault itself is one qplan line, the last.
    lines = [line for line in stderr.splitlines() if line.strip()]
    said = [line for line in lines if line.startswith("qplan: ")]
    assert len(said) == 1 and lines[-1] == said[0], stderr
    progress = re.compile(r"^(bench: |  start |\[\d+/\d+\] )")
    assert all(progress.match(line) for line in lines[:-1]), stderr  # nothing of Ray's in between
    assert "rerun the same command to resume" in said[0] and "Traceback" not in stderr, stderr
    assert ResultsFile(out / "results.jsonl").repair() == 0, "a partial last line in results.jsonl"
    session = json.loads((out / "run.json").read_text())["sessions"][-1]
    assert session["ended"], f"run.json's last session did not end: {session}"


def env_for(head, control: Path) -> dict:
    return {"RAY_AUTH_TOKEN": head.token, "PYTHONPATH": str(ROOT), "QPLAN_TEST_CONTROL": str(control)}


def ctrl_c_trial(folder: Path, out: Path, address: str, env: dict, rng, total: int,
                 resume: Callable[[list[str], dict], subprocess.CompletedProcess] = finish) -> str:
    """One Ctrl-C at a random moment of a bench, then its resume (by default a ``qplan bench``
    process of its own); what happened, or AssertionError."""
    import signal
    import time

    args = bench_args(folder, out, address)
    proc = start(args, env)
    results = out / "results.jsonl"
    wait_for = rng.randint(0, 2)  # rows to wait for before Ctrl-C: 0 is at the first launches
    deadline = time.time() + 180
    while time.time() < deadline and proc.poll() is None and not (out / "run.json").exists():
        time.sleep(0.01)
    while time.time() < deadline and proc.poll() is None and len(keys(results)) < wait_for:
        time.sleep(0.01)
    time.sleep(rng.uniform(0, 0.3))
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=180)
    if proc.returncode == 0:  # it finished before the signal landed
        assert len(keys(results)) == total, (keys(results), stderr)
        return "finished before the signal"
    assert proc.returncode == 130, f"exit {proc.returncode}: {stderr}"
    if not (out / "run.json").exists():  # interrupted while connecting: nothing written
        assert kept_count(stderr) == 0, stderr
        return "interrupted while connecting, nothing written"
    assert_clean_stop(stderr, out)
    kept = kept_count(stderr)
    assert kept == len(keys(results)), f"said {kept} kept, the file holds {len(keys(results))} rows: {stderr}"
    resumed = resume(args, env)
    assert resumed.returncode == 0, resumed.stderr
    found = keys(results)
    assert len(found) == total and len(set(found)) == total, f"{len(found)} rows, {len(set(found))} runs: {resumed.stdout}"
    return f"exit 130 with {kept} kept; resumed to {total} rows, one per run"


def head_stop_trial(folder: Path, out: Path, control: Path, head_node, total: int) -> str:
    """Stop the bench's own cluster mid-bench, then resume on a new one."""
    import time

    (control / "latency").write_text("0.5")
    results = out / "results.jsonl"
    with head_node(cpus=2, object_store_mb=100, env={"PYTHONPATH": str(ROOT)}) as head:
        proc = start(bench_args(folder, out, head.address), env_for(head, control))
        # The cluster to resume on comes up while the first one serves the bench.
        with head_node(cpus=2, object_store_mb=100, env={"PYTHONPATH": str(ROOT)}, wait=False) as again:
            deadline = time.time() + 180
            while time.time() < deadline and proc.poll() is None and len(keys(results)) < 2:
                time.sleep(0.05)
            # This cluster only, as `ray stop` on its machine would stop it; the bench sees its raylet
            # go first, and the rest of the node finishes stopping while the bench reports it.
            head.stop(wait=False)
            _, stderr = proc.communicate(timeout=240)
            assert proc.returncode == 1, f"exit {proc.returncode}: {stderr}"
            assert_clean_stop(stderr, out)
            assert "Ray session ended" in stderr, stderr
            kept = kept_count(stderr)
            assert kept == len(keys(results)), f"said {kept} kept, the file holds {len(keys(results))} rows: {stderr}"
            (control / "latency").unlink()
            again.wait_up()
            resumed = finish(bench_args(folder, out, again.address), env_for(again, control))
    assert resumed.returncode == 0, resumed.stderr
    found = keys(results)
    assert len(found) == total and len(set(found)) == total, f"{len(found)} rows, {len(set(found))} runs"
    return f"exit 1, one line, {kept} kept; resumed on a new cluster to {total} rows, one per run"
