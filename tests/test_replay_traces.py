"""A saved trace run again from the cache (qplan.bench.replay.traces) and the files it names
checked before they are opened (qplan.bench.replay.checks)."""

from __future__ import annotations

import pytest

from qplan.bench.replay.checks import check_problem_file, load_checked
from qplan.bench.replay.traces import query_signature, rerun, summary
from qplan.bench.run import RunOptions, run_planner
from qplan.core.errors import InputFileError, UsageError
from qplan.domains.load import load_problem
from tests.conftest import DOMAINS

P1 = DOMAINS / "blocksworld" / "problems" / "p001.pddl"


@pytest.fixture
def bfs_trace():
    _, trace = run_planner(load_problem(P1), "bfs", RunOptions(budget=50))
    return trace


def test_a_trace_reruns_exactly(bfs_trace):
    check = rerun(bfs_trace)
    assert check.reproduced, check.differences
    assert check.result.wmq == summary(bfs_trace)["wmq"] > 0


def test_a_changed_query_count_is_a_difference(bfs_trace):
    event = bfs_trace.queries()[-1]
    event.wmq_after += 1
    check = rerun(bfs_trace)
    assert not check.reproduced and any("WMQ" in d or "wmq" in d for d in check.differences)


def test_a_changed_budget_is_run_as_recorded_and_shows(bfs_trace):
    bfs_trace.config.budget = 2
    check = rerun(bfs_trace)
    assert not check.reproduced and check.result.status == "budget_exhausted"
    assert len(query_signature(bfs_trace)) > 2


def test_a_trace_without_its_run_config_cannot_rerun(bfs_trace):
    bfs_trace.config = None
    with pytest.raises(UsageError, match="does not record how it was run"):
        rerun(bfs_trace)


def test_a_named_file_that_is_no_problem_is_refused_unread(tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("TOKEN-abc123\n")
    with pytest.raises(InputFileError) as caught:
        check_problem_file(str(secret), None, "t.json")
    assert "not a PDDL problem" in str(caught.value) and "TOKEN" not in str(caught.value)
    with pytest.raises(InputFileError, match="does not exist"):
        check_problem_file(str(tmp_path / "gone.pddl"), None, "t.json")
    with pytest.raises(InputFileError, match="not a PDDL domain"):
        check_problem_file(str(P1), str(secret), "t.json")
    assert load_checked(str(P1), None, "t.json").key.endswith("p001.pddl")
