"""A tampered trace is refused in one line, and never makes a rerun open another file."""

from __future__ import annotations

import json

import pytest

from tests.integrity_helpers import (
    P1,
    assert_one_error_line,
    cli,
)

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
