"""``qplan solve --trace``: a place that cannot be written fails first; a late failure keeps the result."""

from __future__ import annotations

import json

from tests.fault_server import FaultServer
from tests.integrity_helpers import (
    P1,
    assert_one_error_line,
    cli,
)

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
