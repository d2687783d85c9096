"""What a resumed bench reuses (qplan.bench.resume), judged from the result rows alone."""

from __future__ import annotations

import pytest

from qplan.bench.keys import latest_per_run, result_key
from qplan.bench.resume import check_settings, finished_keys, is_infrastructure_error
from qplan.core.errors import UsageError
from qplan.core.records import RunResult
from qplan.core.settings import RunSettings


def row(**fields) -> RunResult:
    base = {"problem": "bw/p1.pddl", "domain": "blocksworld", "planner": "bfs", "success": True, "status": "solved", "budget": 20,
            "problem_sha256": "ab" * 8, "max_steps": 20, "planner_options": {}}
    return RunResult(**{**base, **fields})


def test_rows_of_the_same_settings_resume(tmp_path):
    check_settings([row(), row(seed=1)], tmp_path, RunSettings())


@pytest.mark.parametrize("fields, settings, needle", [
    ({"budget": 5}, {}, "budget=5 (in results.jsonl), not 20"),
    ({"accounting": "strict"}, {}, "accounting='strict'"),
    ({"max_steps": 3}, {}, "max_steps=3"),
    ({"planner_options": {"k": "3"}}, {}, "planner options {'k': '3'}"),
    ({}, {"budget": None}, "budget=20 (in results.jsonl), not None"),
])
def test_a_row_of_other_settings_is_refused_by_name(tmp_path, fields, settings, needle):
    with pytest.raises(UsageError, match="use another --out") as caught:
        check_settings([row(), row(seed=2, **fields)], tmp_path, RunSettings(**settings))
    assert needle in str(caught.value)


def test_rows_written_before_they_recorded_steps_and_options_are_not_refused_for_them(tmp_path):
    check_settings([row(max_steps=None, planner_options=None)], tmp_path, RunSettings(max_steps=4))


def test_infrastructure_errors_are_rerun_and_other_errors_are_not():
    infra = row(seed=1, success=False, status="error", failure_mode="infrastructure", error="model timed out")
    auth = row(seed=2, success=False, status="error", failure_mode="auth")
    plain = row(seed=3, success=False, status="error", failure_mode="error", error="planner bug")
    legacy = row(seed=4, success=False, status="error", failure_mode="error", error="model call failed")
    assert [is_infrastructure_error(r) for r in (infra, auth, plain, legacy, row())] == [True, True, False, True, False]
    rows = [row(), infra, auth, plain, legacy]
    assert finished_keys(rows) == {result_key(row()), result_key(plain)}
    assert finished_keys(rows, retry_errors=False) == {result_key(r) for r in rows}


def test_a_later_row_of_a_run_replaces_an_earlier_one_of_the_same_settings():
    first = row(success=False, status="error", failure_mode="infrastructure")
    again = row(wmq=7)
    other_budget = row(budget=5)
    kept = latest_per_run([first, again, other_budget])
    assert again in kept and first not in kept and other_budget in kept and len(kept) == 2
