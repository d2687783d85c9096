"""Trace files read back (qplan.bench.tracefile): typed settings, checked ids and counts."""

from __future__ import annotations

import json

import pytest

from qplan.bench.run import RunOptions, run_planner
from qplan.bench.tracefile import load_trace
from qplan.core.errors import InputFileError
from qplan.domains.load import load_problem
from tests.conftest import DOMAINS


@pytest.fixture
def trace_path(tmp_path):
    _, trace = run_planner(load_problem(DOMAINS / "blocksworld" / "problems" / "p001.pddl"), "bfs",
                           RunOptions(budget=None))
    path = tmp_path / "t.json"
    path.write_text(trace.model_dump_json())
    return path


def edit(path, change):
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


def test_a_trace_reads_back_with_its_run_config(trace_path):
    trace = load_trace(trace_path)
    assert trace.config.planner == "bfs" and trace.config.budget is None and trace.config.status == "solved"
    assert trace.config.plan and trace.config.problem_path.endswith("p001.pddl")


@pytest.mark.parametrize("change, needle", [
    (lambda d: d["config"].update(budget="twenty"), "config.budget"),
    (lambda d: d["config"].update(budget=True), "config.budget"),
    (lambda d: d["config"].update(seed=None), "config.seed"),
    (lambda d: d["config"].update(max_steps=0), "config.max_steps"),
    (lambda d: d["config"].update(timeout_s=-1), "config.timeout_s"),
    (lambda d: d["config"].update(plan=[1, 2]), "config.plan"),
    (lambda d: d["config"].pop("planner"), "config.planner"),
    (lambda d: d["config"].update(secret_field=1), "config.secret_field"),
    (lambda d: next(e for e in d["events"] if e["kind"] == "query")["query"].update(state_id=999), "not in the trace"),
])
def test_a_damaged_trace_is_refused_by_the_field_at_fault(trace_path, change, needle):
    edit(trace_path, change)
    with pytest.raises(InputFileError) as caught:
        load_trace(trace_path)
    assert needle in str(caught.value) and "\n" not in str(caught.value)


def test_a_trace_that_recorded_no_run_reads_with_no_config(trace_path):
    edit(trace_path, lambda d: d.update(config={}))
    assert load_trace(trace_path).config is None


def test_other_bench_files_are_named_for_what_they_are(tmp_path, trace_path):
    results = tmp_path / "results.jsonl"
    results.write_text(json.dumps({"problem": "p", "wmq": 3}) + "\n" + json.dumps({"problem": "q", "wmq": 1}) + "\n")
    with pytest.raises(InputFileError, match="a results file"):
        load_trace(results)
    manifest = tmp_path / "run.json"
    manifest.write_text(json.dumps({"sessions": [], "runs": 3}))
    with pytest.raises(InputFileError, match="a bench manifest"):
        load_trace(manifest)
