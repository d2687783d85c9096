"""A Ray bench under faults: Ctrl-C at random moments, the cluster stopped mid-bench, an address
that is not a Ray cluster. Every time: exit 130 or one line naming the fault with a resume
hint, ``run.json`` ended, the "kept" count equal to the rows, and a resume that ends with
exactly one row per run.

Each test starts its own throwaway head node (tests.ray_head) and stops only that one.
"""

from __future__ import annotations

import random
import socket
import threading

import pytest

from tests.bench_helpers import problem_folder
from tests.ray_fault_helpers import ROOT, bench_args, ctrl_c_trial, env_for, finish, head_stop_trial
from tests.ray_head import HeadFailed, head_node

pytest.importorskip("ray")
pytestmark = pytest.mark.slow


def test_ctrl_c_at_random_moments_exits_130_and_resumes_with_one_row_per_run(tmp_path):
    """Five Ctrl-Cs in a row, each at a random moment of a bench of fast runs (the case that
    used to abort Ray's driver core on a cancel racing a finishing task)."""
    folder = problem_folder(tmp_path, count=4)
    control = tmp_path / "control"
    control.mkdir()
    rng = random.Random(7)
    try:
        with head_node(cpus=2, object_store_mb=100, env={"PYTHONPATH": str(ROOT)}) as head:
            for attempt in range(5):
                ctrl_c_trial(folder, tmp_path / f"run{attempt}", head.address, env_for(head, control), rng, total=8)
    except HeadFailed as exc:
        pytest.fail(str(exc))


def test_the_cluster_stopped_mid_bench_is_one_line_and_the_bench_resumes_on_a_new_one(tmp_path):
    folder = problem_folder(tmp_path, count=4)
    control = tmp_path / "control"
    control.mkdir()
    try:
        head_stop_trial(folder, tmp_path / "run", control, head_node, total=8)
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
