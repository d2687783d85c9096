"""Each LLM planner's control flow, driven by the scripted model through the real client."""

import pytest

from qplan.planners import registry
from tests.planner_helpers import PLAN, calls, counts_agree, queries, run, steps, valid_in

SEQ = "Reflect: ok.\nThink: ok.\nAction Sequence: "


# -- Boomerang -----------------------------------------------------------------

def test_boomerang_feedback_names_index_and_valid_actions_and_repeats_are_free(tmp_path):
    result, trace, model = run(tmp_path, "boomerang",
                               SEQ + "unstack(a,b), pick-up(b), stack(b,c)",
                               SEQ + ", ".join(PLAN))
    assert result.success and result.plan == PLAN and result.status == "solved"
    assert result.wmq == 4  # unstack(a,b) was asked twice but charged once
    assert result.repeated_queries == 1 and result.invalid_queries == 1
    second = model.history[1].messages[-1]["content"]
    assert "pick-up(b) at index 1 (step 2)" in second
    assert "valid at that point: put-down(a), stack(a,b), stack(a,c)" in second
    assert "States Visited:\nunstack(a,b):\n" in second and "holding block a" in second
    assert [s.failed_index for s in steps(trace)] == [1, None]
    assert steps(trace)[0].proposal == ["unstack(a,b)", "pick-up(b)", "stack(b,c)"]
    assert len(model.history[1].messages) == 4  # system, first ask, first answer, feedback
    counts_agree(result, trace)


def test_boomerang_sequence_short_of_goal_lists_unmet_goals(tmp_path):
    result, _, model = run(tmp_path, "boomerang", SEQ + "unstack(a,b), put-down(a)", SEQ + ", ".join(PLAN))
    assert result.success and result.wmq == 4
    assert "Goal facts still unmet: on(b,c)" in model.history[1].messages[-1]["content"]


def test_boomerang_stops_at_the_goal_even_mid_sequence(tmp_path):
    result, _, _ = run(tmp_path, "boomerang", SEQ + ", ".join(PLAN + ["unstack(b,c)", "put-down(b)"]))
    assert result.success and result.plan == PLAN and result.wmq == 4


def test_boomerang_budget_stop(tmp_path):
    result, trace, _ = run(tmp_path, "boomerang", SEQ + ", ".join(PLAN), budget=2)
    assert result.status == "budget_exhausted" and not result.success and result.wmq == 2
    counts_agree(result, trace)


def test_boomerang_step_limit(tmp_path):
    result, trace, _ = run(tmp_path, "boomerang", SEQ + "pick-up(b)", SEQ + "pick-up(b)", max_steps=2)
    assert result.status == "step_limit" and result.llm_calls == 2 and result.wmq == 0
    counts_agree(result, trace)


def test_unreadable_reply_gets_format_feedback_that_costs_calls_not_wmq(tmp_path):
    result, trace, model = run(tmp_path, "boomerang", "I would move a first.", SEQ + ", ".join(PLAN))
    assert result.success and result.llm_calls == 2 and result.format_retries == 1 and result.wmq == 4
    assert "could not be read" in model.history[1].messages[-1]["content"]
    assert [c.attempt for c in calls(trace)] == [0, 1]
    counts_agree(result, trace)


def test_three_format_retries_then_the_decision_is_spent(tmp_path):
    result, trace, _ = run(tmp_path, "boomerang", *["no idea"] * 4, SEQ + ", ".join(PLAN))
    assert result.success and result.llm_calls == 5 and result.format_retries == 3 and result.steps == 2
    assert steps(trace)[0].data == {"unparseable": True}


def test_boomerang_paper_parsing_needs_the_default_suffix(tmp_path):
    paper = ", ".join(a.replace("(a", "(a:default").replace("(b", "(b:default").replace(",c", ",c:default")
                      .replace(",b)", ",b:default)") for a in PLAN)
    result, _, _ = run(tmp_path, "boomerang", SEQ + paper, parse="paper")
    assert result.success and result.plan == PLAN
    result, trace, model = run(tmp_path, "boomerang", SEQ + ", ".join(PLAN), SEQ + paper, parse="paper")
    assert result.success and result.llm_calls == 2
    assert steps(trace)[0].failed_index == 0  # 'unstack(a,b)' is not how pddlgym spells it


def test_boomerang_paper_parsing_checks_the_goal_only_at_the_end(tmp_path):
    paper = [a.replace("(a", "(a:default").replace("(b", "(b:default").replace(",c", ",c:default")
             .replace(",b)", ",b:default)") for a in PLAN]
    result, _, _ = run(tmp_path, "boomerang", SEQ + ", ".join(paper + ["unstack(b:default,c:default)"]),
                       SEQ + ", ".join(paper), parse="paper")
    assert result.success and result.llm_calls == 2 and result.wmq == 5


# -- Tree of Interaction ---------------------------------------------------------

def toi_reply(ratings=None):
    """Propose k listed valid actions, those of the known plan first; rate by a rule on the text."""
    def reply(messages):
        system, prompt = messages[0]["content"], messages[-1]["content"]
        if "judge how promising" in system:
            return "Think: hm.\nRating: " + (ratings(prompt) if ratings else "maybe")
        k = int(prompt.split("Number of Actions:")[1].split()[0])
        valid = valid_in(prompt)
        ordered = [a for a in PLAN if a in valid] + [a for a in valid if a not in PLAN]
        return "Think: try.\nActions: " + ", ".join(ordered[:k])
    return reply


def test_toi_bfs_takes_few_actions_without_asking_and_never_exceeds_k(tmp_path):
    result, trace, model = run(tmp_path, "toi-bfs", default=toi_reply(), k=2, beam=2)
    assert result.success and result.plan_length >= 4
    for step in steps(trace):
        assert len(step.proposal) <= 2
    # The start state has exactly 2 valid actions: both taken without a propose call.
    assert steps(trace)[0].proposal == ["pick-up(c)", "unstack(a,b)"] and calls(trace)[0].purpose == "rate"
    assert any(c.purpose == "propose" for c in calls(trace))
    counts_agree(result, trace)


def test_toi_bfs_k1_queries_one_action_per_state(tmp_path):
    def reply(messages):
        if "judge how promising" in messages[0]["content"]:
            return "Rating: maybe"
        return "Actions: " + ", ".join(valid_in(messages[-1]["content"]))  # lists them all
    result, trace, _ = run(tmp_path, "toi-bfs", default=reply, k=1, beam=1, max_steps=6)
    for step in steps(trace):
        assert len(step.proposal) <= 1 and len(step.executed) <= 1
    counts_agree(result, trace)


def test_toi_bfs_beam_keeps_b_states(tmp_path):
    result, trace, _ = run(tmp_path, "toi-bfs", default=toi_reply(), k=2, beam=2, max_steps=3)
    expansions_per_iteration = {}
    for call in steps(trace):
        expansions_per_iteration[call.index] = expansions_per_iteration.get(call.index, 0) + 1
    assert max(expansions_per_iteration.values()) <= 2
    assert expansions_per_iteration[0] == 1  # the beam starts with the start state alone


def test_toi_dfs_prunes_children_below_the_threshold(tmp_path):
    # Holding a block is rated impossible: those states are never expanded.
    def ratings(prompt):
        return "impossible" if "holding" in prompt else "maybe"
    result, trace, _ = run(tmp_path, "toi-dfs", default=toi_reply(ratings), k=2, threshold="maybe", max_steps=5)
    assert not result.success
    assert result.status in ("no_plan", "step_limit")
    expanded = [s.data.get("state_id") for s in steps(trace)]
    assert expanded[0] == 0 and len(expanded) == 1  # both children of the start hold a block
    assert result.status == "no_plan" and result.failure_mode == "search_exhausted"
    counts_agree(result, trace)


def test_toi_dfs_solves_with_an_accepting_rater(tmp_path):
    result, trace, _ = run(tmp_path, "toi-dfs", default=toi_reply(), k=2)
    assert result.success
    counts_agree(result, trace)


# -- ReAct family -------------------------------------------------------------------

def act(action: str) -> str:
    return f"Think: go.\nAction: {action}"


def test_react_invalid_action_costs_no_wmq_and_comes_back_as_feedback(tmp_path):
    result, trace, model = run(tmp_path, "react", act("pick-up(b)"), *[act(a) for a in PLAN])
    assert result.success and result.plan == PLAN and result.wmq == 4 and result.invalid_queries == 1
    assert result.llm_calls == 5
    assert "pick-up(b) was refused" in model.history[1].messages[-1]["content"]
    assert len(model.history[-1].messages) == 1 + 2 * 5 - 1  # system + the whole history
    assert queries(trace)[0].response.charged is False
    counts_agree(result, trace)


def test_react_step_limit(tmp_path):
    result, _, _ = run(tmp_path, "react", act("unstack(a,b)"), act("stack(a,b)"), max_steps=2)
    assert result.status == "step_limit" and result.wmq == 2


def test_reflexion_resets_on_a_cycle_and_keeps_its_lesson(tmp_path):
    result, trace, model = run(tmp_path, "reflexion", act("unstack(a,b)"), act("stack(a,b)"),
                               "Reflection: putting a back on b undoes progress.", *[act(a) for a in PLAN])
    assert result.success and result.plan == PLAN
    assert result.wmq == 5  # unstack(a,b), stack(a,b), then put-down(a), pick-up(b), stack(b,c)
    purposes = [c.purpose for c in calls(trace)]
    assert purposes == ["act", "act", "reflect", "act", "act", "act", "act"]
    restart = model.history[3].messages
    assert "putting a back on b undoes progress" in restart[0]["content"] and len(restart) == 2
    assert any(s.feedback == "cycle: reset to the start" for s in steps(trace))
    counts_agree(result, trace)


def test_react_does_not_reset_on_a_cycle(tmp_path):
    result, trace, _ = run(tmp_path, "react", act("unstack(a,b)"), act("stack(a,b)"), *[act(a) for a in PLAN])
    assert result.success and result.plan == ["unstack(a,b)", "stack(a,b)"] + PLAN
    assert all(c.purpose == "act" for c in calls(trace))


def test_react_select_returns_the_shortest_explored_path(tmp_path):
    replies = ["State: 0\nAction: unstack(a,b)", "State: 1\nAction: stack(a,c)", "State: 1\nAction: put-down(a)",
               "State: 9\nAction: pick-up(b)", "State: 3\nAction: pick-up(b)", "State: 4\nAction: stack(b,c)"]
    result, trace, model = run(tmp_path, "react-select", *replies)
    assert result.success and result.plan == PLAN
    assert result.wmq == 5 and result.llm_calls == 6
    assert "there is no visited state 9" in model.history[4].messages[-1]["content"]
    assert "[2]" in model.history[2].messages[-1]["content"]  # the new state is listed with its number
    counts_agree(result, trace)


# -- I/O --------------------------------------------------------------------------

@pytest.mark.parametrize("planner", ["io", "io-p", "io-cot", "io-cot-p"])
def test_io_makes_exactly_one_call(planner, tmp_path):
    result, trace, model = run(tmp_path, planner, "Action Sequence: " + ", ".join(PLAN))
    assert result.success and result.llm_calls == 1 and result.wmq == 4
    system = model.history[0].messages[0]["content"]
    assert "Here is an example problem with its answer." in system
    counts_agree(result, trace)


def test_io_variants_differ_in_their_prompts(tmp_path):
    systems = {}
    for planner in ("io", "io-p", "io-cot", "io-cot-p"):
        _, _, model = run(tmp_path, planner, "Action Sequence: " + ", ".join(PLAN))
        systems[planner] = model.history[0].messages[0]["content"]
        model.history.clear()
    assert "never pick-up(x)" in systems["io-p"] and "never pick-up(x)" not in systems["io"]
    assert "Steps:" in systems["io-cot"] and "Goal:" in systems["io-cot-p"] and "Goal:" not in systems["io-cot"]


def test_io_format_retry_and_failure_modes(tmp_path):
    result, _, _ = run(tmp_path, "io", "hmm", "Action Sequence: " + ", ".join(PLAN))
    assert result.success and result.llm_calls == 2
    result, _, _ = run(tmp_path, "io", "Action Sequence: pick-up(b)")
    assert result.status == "no_plan" and result.failure_mode == "invalid_action" and result.llm_calls == 1
    result, _, _ = run(tmp_path, "io", "Action Sequence: unstack(a,b)")
    assert result.failure_mode == "goal_not_reached" and result.wmq == 1
    result, _, _ = run(tmp_path, "io", *["no plan"] * 4)
    assert result.failure_mode == "unparseable" and result.llm_calls == 4


# -- shared -------------------------------------------------------------------------

def test_every_llm_planner_is_registered_and_needs_a_model():
    names = {"boomerang", "toi-bfs", "toi-dfs", "react", "react-select", "reflexion", "io", "io-p", "io-cot",
             "io-cot-p"}
    assert names <= set(registry.PLANNERS)
    assert all(registry.spec(n).needs_model for n in names)


def test_render_llm_asks_the_model_for_state_text_once_per_state(tmp_path):
    def reply(messages):
        if "plain English" in messages[0]["content"]:
            return "A described state."
        return SEQ + ", ".join(PLAN)
    result, trace, model = run(tmp_path, "boomerang", default=reply, render="llm")
    assert result.success
    renders = [c for c in calls(trace) if c.purpose.startswith("render")]
    assert [c.purpose for c in renders] == ["render_state", "render_goal"]
    assert "A described state." in model.history[-1].messages[-1]["content"]
    counts_agree(result, trace)


def test_bad_planner_options_are_usage_errors(tmp_path):
    from qplan.core.errors import UsageError

    with pytest.raises(UsageError, match="k="):
        run(tmp_path, "toi-bfs", k="many")
    with pytest.raises(UsageError, match="threshold"):
        run(tmp_path, "toi-dfs", threshold="perhaps")
    with pytest.raises(UsageError, match="parse"):
        run(tmp_path, "boomerang", parse="loose")
