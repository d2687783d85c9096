"""``--ray-address`` naming a port that accepts connections but is not Ray: the bench gives
up after ``--ray-connect-timeout``, in one line, before anything is written."""

from __future__ import annotations

import socket
import threading

import pytest

from tests.bench_helpers import problem_folder
from tests.ray_fault_helpers import bench_args, finish

pytest.importorskip("ray")
pytestmark = pytest.mark.slow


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
        done = finish([*bench_args(folder, out, address), "--ray-connect-timeout", "5"],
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
