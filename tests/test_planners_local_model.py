"""Every LLM planner once with the real bundled model on a 2-step problem.

Success is not expected (the 270M base model plans poorly); a clean finish and counts that
agree with the trace and the call log are."""

import pytest

from qplan.bench.run import RunOptions, run_planner
from qplan.domains.load import load_problem
from qplan.llm.store import Store
from tests.conftest import DOMAINS
from tests.planner_helpers import counts_agree

PLANNERS = ["boomerang", "toi-bfs", "toi-dfs", "react", "react-select", "reflexion", "io", "io-p", "io-cot",
            "io-cot-p"]
TWO_STEPS = """(define (problem two) (:domain blocksworld) (:objects a b)
 (:init (ontable a) (ontable b) (clear a) (clear b) (handempty))
 (:goal (and (on a b))))
"""


@pytest.mark.slow
@pytest.mark.parametrize("planner", PLANNERS)
def test_planner_runs_cleanly_on_the_local_model(planner, tmp_path):
    path = tmp_path / "two.pddl"
    path.write_text(TWO_STEPS)
    problem = load_problem(path, DOMAINS / "blocksworld" / "domain.pddl")
    options = RunOptions(budget=20, max_steps=1, model="local/gemma3-270m", seed=0,
                         planner_options={"max_tokens": 40, "format_retries": 0, "temperature": 0.0})
    result, trace = run_planner(problem, planner, options)
    assert result.status in ("solved", "step_limit", "no_plan", "budget_exhausted"), result.error
    assert result.llm_calls >= 1
    assert result.success == (result.status == "solved")
    counts_agree(result, trace)
    logged = Store().calls(run_id=trace.run_id, limit=1000)
    assert len(logged) == result.llm_calls and all(row.error is None for row in logged)
    assert result.prompt_tokens == sum(row.prompt_tokens for row in logged) > 0
