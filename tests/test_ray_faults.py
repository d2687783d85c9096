"""A Ray bench under faults: Ctrl-C at random moments, the cluster stopped mid-bench, an address
that is not a Ray cluster. Every time: exit 130 or one line naming the fault with a resume
hint, ``run.json`` ended, the "kept" count equal to the rows, and a resume that ends with
exactly one row per run.

Each test starts its own throwaway head node (tests.ray_head) and stops only that one.
"""

from __future__ import annotations

import json
import os
import random
import re
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from qplan.bench.keys import result_key
from qplan.bench.results import ResultsFile, iter_results
from tests import ray_helpers
from tests.bench_helpers import problem_folder
from tests.conftest import ctrl_c_works
from tests.ray_head import HeadFailed, head_node

pytest.importorskip("ray")
ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.slow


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
    # Without a terminal, progress lines go to stderr too; the fault itself is one qplan line, the last.
    lines = [line for line in stderr.splitlines() if line.strip()]
    said = [line for line in lines if line.startswith("qplan: ")]
    assert len(said) == 1 and lines[-1] == said[0], stderr
    progress = re.compile(r"^(bench: |  start |\[\d+/\d+\] )")
    assert all(progress.match(line) for line in lines[:-1]), stderr  # nothing of Ray's in between
    assert "rerun the same command to resume" in said[0] and "Traceback" not in stderr
    assert ResultsFile(out / "results.jsonl").repair() == 0
    assert json.loads((out / "run.json").read_text())["sessions"][-1]["ended"]


def env_for(head, control: Path) -> dict:
    return {"RAY_AUTH_TOKEN": head.token, "PYTHONPATH": str(ROOT), "QPLAN_TEST_CONTROL": str(control)}


def test_ctrl_c_at_random_moments_exits_130_and_resumes_with_one_row_per_run(tmp_path):
    """Five Ctrl-Cs in a row, each at a random moment of a bench of fast runs (the case that
    used to abort Ray's driver core on a cancel racing a finishing task)."""
    folder = problem_folder(tmp_path, count=4)
    control = tmp_path / "control"
    control.mkdir()
    total = 8  # 4 problems x (io, classical)
    rng = random.Random(7)
    try:
        with head_node(cpus=2, object_store_mb=100, env={"PYTHONPATH": str(ROOT)}) as head:
            env = env_for(head, control)
            for attempt in range(5):
                out = tmp_path / f"run{attempt}"
                args = bench_args(folder, out, head.address)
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
                if proc.returncode == 0:  # it finished before the signal landed: nothing to check
                    assert len(keys(results)) == total
                    continue
                assert proc.returncode == 130, stderr
                if not (out / "run.json").exists():  # interrupted while connecting: nothing written
                    assert kept_count(stderr) == 0
                    continue
                assert_clean_stop(stderr, out)
                assert kept_count(stderr) == len(keys(results))
                resumed = finish(args, env)
                assert resumed.returncode == 0, resumed.stderr
                found = keys(results)
                assert len(found) == total and len(set(found)) == total
    except HeadFailed as exc:
        pytest.fail(str(exc))


def test_the_cluster_stopped_mid_bench_is_one_line_and_the_bench_resumes_on_a_new_one(tmp_path):
    folder = problem_folder(tmp_path, count=4)
    control = tmp_path / "control"
    control.mkdir()
    (control / "latency").write_text("0.5")
    out = tmp_path / "run"
    results = out / "results.jsonl"
    try:
        with head_node(cpus=2, object_store_mb=100, env={"PYTHONPATH": str(ROOT)}) as head:
            env = env_for(head, control)
            proc = start(bench_args(folder, out, head.address), env)
            deadline = time.time() + 180
            while time.time() < deadline and proc.poll() is None and len(keys(results)) < 2:
                time.sleep(0.05)
            head.stop()  # this test's cluster only, as `ray stop` would stop it
            _, stderr = proc.communicate(timeout=240)
        assert proc.returncode == 1, stderr
        assert_clean_stop(stderr, out)
        assert "Ray session ended" in stderr
        assert kept_count(stderr) == len(keys(results))
        (control / "latency").unlink()
        with head_node(cpus=2, object_store_mb=100, env={"PYTHONPATH": str(ROOT)}) as again:
            resumed = finish(bench_args(folder, out, again.address), env_for(again, control))
        assert resumed.returncode == 0, resumed.stderr
        found = keys(results)
        assert len(found) == 8 and len(set(found)) == 8
    except HeadFailed as exc:
        pytest.fail(str(exc))


def test_an_address_that_is_not_ray_fails_in_one_line_before_anything_is_written(tmp_path):
    folder = problem_folder(tmp_path, count=1)
    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen(16)
    accepted = []

    def accept():
        try:
            while True:
                accepted.append(listener.accept()[0])  # hold connections open, answer nothing
        except OSError:
            pass

    threading.Thread(target=accept, daemon=True).start()
    out = tmp_path / "run"
    address = f"127.0.0.1:{listener.getsockname()[1]}"
    try:
        # With a token Ray gets as far as the connection, where a port that is not Ray's hangs it.
        done = finish([*bench_args(folder, out, address), "--ray-connect-timeout", "8"],
                      {"RAY_AUTH_TOKEN": "0" * 64})
    finally:
        listener.close()
        for conn in accepted:
            conn.close()
    assert done.returncode == 1, done.stderr
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "cannot connect to the Ray cluster at" in lines[0], done.stderr
    assert lines[0].startswith("qplan: ")
    assert not out.exists()
