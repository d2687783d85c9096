from qplan.core.oracle import BudgetedOracle
from qplan.core.records import LLMCallEvent, RunResult, SearchStats, Trace


def test_run_result_round_trips_through_json():
    result = RunResult(problem="bw/p001.pddl", domain="blocksworld", planner="classical", success=True,
                       status="solved", plan=["pick-up(a)", "stack(a,b)"], wmq=7, budget=20, plan_length=2,
                       optimal_length=2, cost_usd=None, seed=3, search_stats=SearchStats(expanded=3, generated=9, evaluated=8))
    again = RunResult.model_validate_json(result.model_dump_json())
    assert again == result
    assert again.optimal
    assert again.cost_usd is None


def test_trace_round_trips_with_every_event_kind(line_world):
    oracle = BudgetedOracle(line_world, budget=5)
    oracle.query(0, "inc")
    oracle.query(0, "dec")
    oracle.note("hello", x=1)
    oracle.record(LLMCallEvent(model="fake/m", text="Action: inc", prompt_tokens=5, completion_tokens=2))
    text = oracle.trace.model_dump_json()
    again = Trace.model_validate_json(text)
    assert again == oracle.trace
    assert [e.kind for e in again.events] == ["query", "query", "note", "llm"]
    assert again.states == [["at(0)"], ["at(1)"]]


def test_records_reject_unknown_fields():
    import pydantic
    import pytest

    with pytest.raises(pydantic.ValidationError):
        RunResult.model_validate({"problem": "p", "domain": "d", "planner": "x", "success": True,
                                  "status": "solved", "surprise": 1})
    with pytest.raises(pydantic.ValidationError):
        RunResult.model_validate({"problem": "p", "domain": "d", "planner": "x", "success": True, "status": "won"})
