"""The planbench and backprompt planners driven by the scripted model, and the planbench/ recorded model."""

from __future__ import annotations

import json

import pytest

from qplan.bench.run import RunOptions, run_planner
from qplan.core.errors import TranscriptError
from qplan.core.records import LLMCallEvent, StepEvent
from qplan.domains.load import load_problem
from qplan.llm.fake import scripted
from qplan.llm.planbench_runs import answer
from qplan.planners.planbench import prompts
from qplan.planners.planbench.pddl_text import read_problem
from qplan.planners.planbench.vocab import BLOCKSWORLD
from tests.conftest import DOMAINS

# instance-1: b on a; goal a on b.  instance-2: a on b, c on the table; goal b on c.
EXAMPLE = """(define (problem one) (:domain blocksworld) (:objects a b)
 (:init (ontable a) (on b a) (clear b) (handempty)) (:goal (and (on a b))))
"""
QUERY = """(define (problem two) (:domain blocksworld) (:objects a b c)
 (:init (on a b) (ontable b) (ontable c) (clear a) (clear c) (handempty)) (:goal (and (on b c))))
"""
GOOD = ("unstack the red block from on top of the blue block\nput down the red block\npick up the blue block\n"
        "stack the blue block on top of the orange block\n[PLAN END]")
# step 2 cannot run: the blue block is under the red one
BAD = "pick up the red block\npick up the blue block\n[PLAN END]"


@pytest.fixture
def folder(tmp_path):
    problems = tmp_path / "generated_basic"
    problems.mkdir()
    (problems / "instance-1.pddl").write_text(EXAMPLE)
    (problems / "instance-2.pddl").write_text(QUERY)
    (tmp_path / "domain.pddl").write_text((DOMAINS / "blocksworld" / "domain.pddl").read_text())
    plans = {"instance-1.pddl": {"plan": "(unstack b a)\n(put-down b)\n(pick-up a)\n(stack a b)"}}
    (tmp_path / "optimal_plans_generated_basic.json").write_text(json.dumps(plans))
    return tmp_path


def run(folder, planner, *replies, **options):
    model = scripted("planbench-test")
    model.queue.clear()
    model.enqueue(*replies)
    problem = load_problem(folder / "generated_basic" / "instance-2.pddl", folder / "domain.pddl")
    result, trace = run_planner(problem, planner, RunOptions(budget=None, model="fake/planbench-test", cache="off",
                                                             planner_options=options))
    return result, trace, [e for e in trace.events if isinstance(e, LLMCallEvent)]


def test_one_shot_prompt_is_planbench_layout_with_the_previous_instance_as_example(folder):
    result, trace, calls = run(folder, "planbench", GOOD)
    expected = prompts.nl_prompt(prompts.intro("blocksworld", "base"), read_problem(folder / "generated_basic" /
                                 "instance-2.pddl"), BLOCKSWORLD,
                                 (read_problem(folder / "generated_basic" / "instance-1.pddl"),
                                  [("unstack", ("b", "a")), ("put-down", ("b",)), ("pick-up", ("a",)),
                                   ("stack", ("a", "b"))]), final_newline=True)
    assert calls[0].messages[1]["content"] == expected
    assert calls[0].messages[0]["content"].startswith("You are the planner assistant")
    assert "unstack the blue block from on top of the red block\n" in expected  # the example's plan, worded
    assert result.status == "solved" and result.wmq == 4 and result.llm_calls == 1
    step = next(e for e in trace.events if isinstance(e, StepEvent))
    assert step.data["extracted"] == ["(unstack a b)", "(put-down a)", "(pick-up b)", "(stack b c)"]


def test_a_plan_that_fails_costs_the_steps_before_the_failure(folder):
    result, _, _ = run(folder, "planbench", BAD, prompt="zero_shot")
    assert result.status == "no_plan" and result.wmq == 0 and "step 1" in result.error
    result, _, _ = run(folder, "planbench", "unstack the red block from on top of the blue block\n"
                       "stack the red block on top of the orange block", prompt="zero_shot")
    assert result.status == "no_plan" and result.wmq == 2 and result.failure_mode == "goal_not_reached"


def test_zero_shot_pddl_prompt_and_reply(folder):
    reply = "(unstack a b)\n(put-down a)\n(pick-up b)\n(stack b c)"
    result, _, calls = run(folder, "planbench", reply, prompt="zero_shot", form="pddl")
    prompt = calls[0].messages[1]["content"]
    assert prompt.startswith("Here is a pddl domain, a planning problem.") and "[QUERY PROBLEM]\n(define (problem two)" in prompt
    assert "(define (domain blocksworld)" in prompt and "[PROBLEM]" not in prompt
    assert result.status == "solved"


def test_backprompt_feeds_back_the_first_failure_and_stops_when_valid(folder):
    result, trace, calls = run(folder, "backprompt", BAD, GOOD)
    assert result.status == "solved" and result.llm_calls == 2
    feedback = calls[1].messages[-1]
    assert feedback["role"] == "user" and feedback["content"] == (
        "The above plan is invalid.The following action at step 1 has an unmet precondition:\n"
        "pick up the red block\nThe unmet precondition is:\nthe red block is on the table")
    assert calls[1].messages[1]["content"].endswith("[PLAN]")  # back-prompting: no final newline
    assert result.wmq == 4  # the refused step costs nothing; the good plan's four steps do
    rounds = [e.data["round"] for e in trace.events if isinstance(e, StepEvent)]
    assert rounds == [1, 2]


def test_backprompt_stops_after_its_rounds_without_sending_the_last_feedback(folder):
    result, _, calls = run(folder, "backprompt", BAD, BAD, BAD, rounds=2)
    assert result.status == "no_plan" and result.llm_calls == 2 and result.steps == 2
    assert [m["role"] for m in calls[-1].messages] == ["system", "user", "assistant", "user"]


def test_backprompt_repeated_transitions_are_charged_once(folder):
    partial = "unstack the red block from on top of the blue block\nstack the red block on top of the blue block"
    result, _, _ = run(folder, "backprompt", partial, GOOD)
    # round 1 executes unstack(a,b), stack(a,b); round 2 repeats unstack(a,b) for free
    assert result.status == "solved" and result.wmq == 2 + 3


def test_backprompt_stops_when_the_conversation_outgrows_the_context_window(folder):
    model = scripted("planbench-test")
    first = run(folder, "backprompt", GOOD)[2][0].messages
    words = sum(len(m["content"].split()) for m in first)
    model.context_tokens = words + 10 + 5
    try:
        result, trace, calls = run(folder, "backprompt", BAD, GOOD, max_tokens=10)
    finally:
        model.context_tokens = None
    assert result.status == "context_exhausted" and len(calls) == 1
    assert any(getattr(e, "data", {}).get("context_window_hit") for e in trace.events)


def test_planbench_model_answers_a_results_file_by_instance(tmp_path):
    path = tmp_path / "results.json"
    path.write_text(json.dumps({"instances": [
        {"instance_id": 7, "llm_raw_response": "pick up the red block"},
        {"instance_id": 8, "messages": [{"role": "user", "content": "q"}, {"role": "assistant", "content": "one"},
                                        {"role": "user", "content": "f"}, {"role": "assistant", "content": "two"}]}]}))
    assert answer(str(path), {"problem": "generated_basic/instance-7.pddl"}) == "pick up the red block"
    assert answer(str(path), {"problem": "x/instance-8.pddl", "call_index": 1}) == "two"
    with pytest.raises(TranscriptError, match="no run of instance 9"):
        answer(str(path), {"problem": "x/instance-9.pddl"})
    with pytest.raises(TranscriptError, match="call 3 asked for one more"):
        answer(str(path), {"problem": "x/instance-8.pddl", "call_index": 2})


def test_a_recorded_context_window_hit_is_answered_as_the_api_did(folder, tmp_path):
    path = tmp_path / "task_1_plan_generation_backprompting.json"
    path.write_text(json.dumps({"instances": [{"instance_id": 2, "context_window_hit": True, "messages": [
        {"role": "system", "content": "s"}, {"role": "user", "content": "q"}, {"role": "assistant", "content": BAD}]}]}))
    problem = load_problem(folder / "generated_basic" / "instance-2.pddl", folder / "domain.pddl")
    result, trace = run_planner(problem, "backprompt", RunOptions(budget=None, model=f"planbench/{path}", cache="off"))
    assert result.status == "context_exhausted" and result.llm_calls == 1
    assert any(getattr(e, "data", {}).get("context_window_hit") for e in trace.events)


def test_one_shot_without_a_previous_instance_is_sent_zero_shot_with_a_note(tmp_path):
    (tmp_path / "domain.pddl").write_text((DOMAINS / "blocksworld" / "domain.pddl").read_text())
    (tmp_path / "alone.pddl").write_text(QUERY)
    model = scripted("planbench-test")
    model.queue.clear()
    model.enqueue(GOOD)
    problem = load_problem(tmp_path / "alone.pddl", tmp_path / "domain.pddl")
    result, trace = run_planner(problem, "planbench", RunOptions(budget=None, model="fake/planbench-test",
                                                                 cache="off"))
    prompt = next(e for e in trace.events if isinstance(e, LLMCallEvent)).messages[1]["content"]
    assert prompt.count("[STATEMENT]") == 1 and "What is the plan to achieve my goal?" in prompt
    assert any("zero-shot prompt" in getattr(e, "text", "") for e in trace.events)
    assert result.status == "solved"


def test_the_example_plan_comes_from_a_results_file_when_given(folder, tmp_path):
    results = tmp_path / "results.json"
    results.write_text(json.dumps({"instances": [{"instance_id": 1, "ground_truth_plan": ["(unstack b a)",
                                                                                           "(put-down b)"]}]}))
    _, trace, calls = run(folder, "planbench", GOOD, example_plans=str(results))
    prompt = calls[0].messages[1]["content"]
    assert "[PLAN]\nunstack the blue block from on top of the red block\nput down the blue block\n[PLAN END]" in prompt
    assert any(str(results) in getattr(e, "text", "") for e in trace.events)


def test_state_tracking_prompt_and_reply(folder):
    reply = "\n".join(f"{n}. Current State: ...\n   Action: {line}" for n, line in enumerate(GOOD.split("\n")[:4], 1))
    result, _, calls = run(folder, "planbench", reply + "\n[PLAN END]", prompt="state_tracking")
    prompt = calls[0].messages[1]["content"]
    assert "The plan correctness is defined" in prompt and prompt.count("Current State:") == 4
    assert prompt.endswith("My plan is as follows:\n\n[PLAN]\n")
    assert result.status == "solved"
