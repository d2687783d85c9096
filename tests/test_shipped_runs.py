"""A remote run needs only what the driver ships: the problem's text, never its path."""

from __future__ import annotations

import json
import shutil

from qplan.bench.job import make_job, run_job, run_options
from qplan.bench.plan import BenchConfig, RunSpec, plan_runs
from qplan.bench.run import run_planner
from qplan.core.records import RunResult
from qplan.domains.load import load_problem
from tests.bench_helpers import problem_folder
from tests.conftest import DOMAINS


def _same(one: RunResult, other: RunResult) -> bool:
    drop = {"wall_s", "world_s", "llm_s", "search_stats", "run_id", "trace_file"}  # a fresh id each run; the file is the driver's
    return one.model_dump(exclude=drop) == other.model_dump(exclude=drop)


def test_a_shipped_run_gives_the_local_result_after_its_files_are_gone(tmp_path):
    folder = problem_folder(tmp_path, count=2)
    cooking = tmp_path / "problems" / "cooking"
    cooking.mkdir()
    shutil.copyfile(DOMAINS / "cooking" / "problems" / "base_cut-s1.json", cooking / "base_cut-s1.json")
    config = BenchConfig(problems=[str(folder)], planners=["bfs", "classical"], out=tmp_path / "o")
    specs = plan_runs(config) + plan_runs(BenchConfig(problems=[str(cooking)], planners=["bfs"], out=tmp_path / "o"))
    assert {s.problem_path.rsplit(".", 1)[1] for s in specs} == {"pddl", "json"}
    jobs = {s.key: make_job(s, config.shared()) for s in specs}
    local = {}
    for spec in specs:  # the same run straight from the driver's files
        problem = load_problem(spec.problem_path, spec.domain_path)
        local[spec.key], _ = run_planner(problem, spec.planner, run_options(jobs[spec.key]))
    shutil.rmtree(tmp_path / "problems")  # the worker side never looks at the driver's files
    for spec in specs:
        payload = run_job(jobs[spec.key])
        result = RunResult.model_validate_json(payload["result"])
        assert _same(result, local[spec.key]), spec
        assert result.optimal_length == local[spec.key].optimal_length is not None
        trace = json.loads(payload["trace"])
        assert trace["config"]["problem_path"] == spec.problem_path
        assert payload["ended"] >= payload["started"]


def test_a_usage_error_inside_a_shipped_run_is_that_runs_error(tmp_path):
    task = tmp_path / "cooking" / "base_cut-s1.json"
    task.parent.mkdir()
    shutil.copyfile(DOMAINS / "cooking" / "problems" / "base_cut-s1.json", task)
    spec = RunSpec(str(task), None, "classical", None, 0)  # plan_runs would refuse it; a worker must too
    config = BenchConfig(problems=[str(task)], planners=["bfs"], out=tmp_path / "o")
    payload = run_job(make_job(spec, config.shared()))
    result = RunResult.model_validate_json(payload["result"])
    assert result.status == "error" and result.problem == "cooking/base_cut-s1.json" and payload["trace"] is None
    assert "reads only PDDL" in result.error and "qplan-run-" not in result.error  # no worker scratch path
