"""``profile=paper``: each rule of the paper's code (../shared/specs/paper_toi_react.md), driven
call by call by the scripted model through the real client and oracle."""

import pytest

from qplan.bench.run import RunOptions, run_planner
from qplan.core.errors import UsageError
from qplan.core.order import ActionOrder, RecordedOrder
from qplan.domains.load import load_problem
from qplan.llm.fake import scripted
from qplan.planners import registry
from tests.conftest import DOMAINS
from tests.planner_helpers import PLAN, PROBLEM, calls, counts_agree, queries, run

# a, b and c on the table; goal a on b. Three pick-ups are valid at the start (more than k=2).
TABLE3 = """(define (problem table3) (:domain blocksworld) (:objects a b c)
 (:init (ontable a) (ontable b) (ontable c) (clear a) (clear b) (clear c) (handempty))
 (:goal (and (on a b))))
"""
ERROR = "Error in your previous answer:"


def acts(*actions: str) -> str:
    return "Think: try these.\nActions: " + ", ".join(actions)


def rating(word: str) -> str:
    return f"Think: judged.\nRating: {word}"


def solve(tmp_path, planner, *replies, text=TABLE3, order=None, max_steps=20, **options):
    path = tmp_path / "p.pddl"
    path.write_text(text)
    problem = load_problem(path, DOMAINS / "blocksworld" / "domain.pddl")
    model = scripted("paper")
    model.enqueue(*replies)
    result, trace = run_planner(problem, planner, RunOptions(
        budget=None, max_steps=max_steps, model="fake/paper", cache="off", planner_options=options,
        action_order=order or ActionOrder()))
    counts_agree(result, trace)
    return result, trace, model


def purposes(trace) -> list[str]:
    return [c.purpose for c in calls(trace)]


def user_text(call) -> str:
    return call.messages[-1]["content"]


class Reversed(ActionOrder):
    name = "reversed"

    def arrange(self, actions):
        return sorted(actions, reverse=True)


# -- the profile itself ----------------------------------------------------------

def test_paper_profile_fills_every_listed_option_and_explicit_options_win():
    filled = registry.create("toi-dfs", {"profile": "paper", "rate_cache": "true", "k": 2}).opts
    assert filled.rate_cache is True and filled.k == 2 and filled.profile == "paper"
    paper = registry.spec("toi-dfs").paper_options()
    assert {name: getattr(filled, name) for name in paper if name != "rate_cache"} == \
        {name: value for name, (_, value, _) in paper.items() if name != "rate_cache"}
    plain = registry.create("toi-dfs", {"k": 3}).opts  # the default profile changes nothing
    assert plain == registry.spec("toi-dfs").planner_class().Options(k=3)
    assert registry.create("io", {"profile": "default"}).opts == registry.create("io").opts


@pytest.mark.parametrize("planner,options,message", [
    ("toi-bfs", {"profile": "papr"}, "unknown profile 'papr'"),
    ("react-select", {"profile": "paper"}, "react-select has no paper profile"),
    ("classical", {"profile": "paper"}, "classical has no paper profile"),
])
def test_unknown_profile_or_planner_without_one_is_a_usage_error(planner, options, message):
    with pytest.raises(UsageError, match=message):
        registry.create(planner, options)


def test_bad_profile_option_values_are_usage_errors(tmp_path):
    with pytest.raises(UsageError, match="revisit"):
        solve(tmp_path, "toi-dfs", profile="paper", revisit="perhaps")
    with pytest.raises(UsageError, match="goal_check=.sometimes.: Input should be .generated. or .selected."):
        solve(tmp_path, "toi-bfs", goal_check="sometimes")


# -- order sources -------------------------------------------------------------------

def test_recorded_order_is_looked_up_by_the_set_offered_and_falls_back_to_sorted():
    order = RecordedOrder([["unstack(c,a)", "pick-up(b)"], ["stack(b,c)", "put-down(b)"]])
    assert order.arrange(["pick-up(b)", "unstack(c,a)"]) == ["unstack(c,a)", "pick-up(b)"]
    assert order.arrange(["put-down(b)", "stack(b,c)"]) == ["stack(b,c)", "put-down(b)"]
    assert order.arrange(["b()", "a()"]) == ["a()", "b()"] and order.misses == 1 and order.hits == 2
    assert ActionOrder().arrange(["b()", "a()"]) == ["a()", "b()"]


# -- ToI: skip rule, offered actions ---------------------------------------------------------

def test_skip_rule_takes_k_or_fewer_offered_actions_without_a_call_in_the_given_order(tmp_path):
    # The small problem's start has exactly two valid actions: no proposal call.
    for order, executed in ((None, ["pick-up(c)", "unstack(a,b)"]), (Reversed(), ["unstack(a,b)", "pick-up(c)"])):
        result, trace, _ = solve(tmp_path, "toi-dfs", rating("impossible"), rating("impossible"),
                                 text=PROBLEM, order=order, profile="paper")
        assert purposes(trace) == ["rate", "rate"]
        assert [q.query.action for q in queries(trace)] == executed
        # Rated last first: the child of the action executed last is rated first.
        assert ("holding block c" if executed[-1] == "pick-up(c)" else "holding block a") in \
            user_text(calls(trace)[0])
        assert result.status == "no_plan" and result.wmq == 2


def test_offered_actions_exclude_those_taken_so_a_revisited_state_may_offer_none(tmp_path):
    # start -> (pick-up(c), unstack(a,b)) skipped; holding c -> (put-down(c), stack(c,a)) skipped;
    # the start is reached again and pushed again (revisit), but has no untried action left.
    result, trace, _ = solve(tmp_path, "toi-dfs",
                             rating("impossible"), rating("sure"),   # holding a, then holding c (last first)
                             rating("impossible"), rating("sure"),   # c on a, then the start again
                             text=PROBLEM, profile="paper", max_steps=3)
    from_start = [q for q in queries(trace) if q.query.state_id == 0]
    assert len(from_start) == 2  # the revisited start was not offered its actions again
    assert purposes(trace) == ["rate"] * 4
    assert result.wmq == 4 and result.status == "step_limit"


# -- ToI: reading a proposal ------------------------------------------------------------

def test_a_proposal_must_name_exactly_two_offered_actions_and_a_repeat_is_executed_once(tmp_path):
    result, trace, _ = solve(
        tmp_path, "toi-dfs",
        acts("pick-up(a:default)"),                                            # one: re-prompt
        acts("pick-up(a:default)", "pick-up(b:default)", "pick-up(c:default)"),  # three: re-prompt
        acts("pick-up(a)", "pick-up(b:default)"),                               # no :default suffix
        acts("pick-up(a:default)", "pick-up(a :default)"),                      # a repeat (spaces removed)
        rating("sure"),
        acts("stack(a:default,b:default)", "put-down(a:default)"),
        rating("maybe"),  # the start again, rated first (last child)
        rating("sure"),   # the goal: the stack top is a goal, the run stops
        profile="paper")
    assert result.success and result.plan == ["pick-up(a)", "stack(a,b)"]
    assert purposes(trace) == ["propose"] * 4 + ["rate", "propose", "rate", "rate"]
    prompts = [user_text(c) for c in calls(trace)]
    assert not prompts[0].startswith(ERROR)
    assert prompts[1].startswith(f"{ERROR} 1 actions were given but 2 were asked for")
    assert prompts[2].startswith(f"{ERROR} 3 actions were given but 2 were asked for")
    assert prompts[3].startswith(f"{ERROR} 'pick-up(a)' is not one of the valid actions")
    assert "- pick-up(a:default)" in prompts[0]  # the prompt spells actions as the strict reading wants
    assert [q.query.action for q in queries(trace)] == ["pick-up(a)", "stack(a,b)", "put-down(a)"]
    assert [c.attempt for c in calls(trace)][:4] == [0, 1, 2, 3]


def test_five_failed_attempts_lose_the_state_and_the_error_is_carried_to_the_next_state(tmp_path):
    bad = acts("pick-up(c:default)", "put-down(a:default)")  # pick-up(c) is not valid while holding a
    replies = [acts("pick-up(a:default)", "pick-up(b:default)"), rating("sure"), rating("sure"),
               *[bad] * 5, acts("put-down(b:default)", "stack(b:default,c:default)"),
               rating("impossible"), rating("impossible")]
    result, trace, _ = solve(tmp_path, "toi-dfs", *replies, profile="paper", max_steps=3)
    got = calls(trace)
    assert purposes(trace) == ["propose", "rate", "rate"] + ["propose"] * 6 + ["rate", "rate"]
    assert [c.attempt for c in got[3:8]] == [0, 1, 2, 3, 4]  # five calls, then holding a is given up
    assert "holding block a" in user_text(got[3]) and "holding block b" in user_text(got[8])
    # The last failure's error line opens the first prompt about the next state.
    assert user_text(got[8]).startswith(f"{ERROR} 'pick-up(c:default)' is not one of the valid actions")
    assert got[8].attempt == 0 and result.status == "step_limit" and result.wmq == 4

    _, trace, _ = solve(tmp_path, "toi-dfs", *replies, profile="paper", carry_feedback="false", max_steps=3)
    assert not user_text(calls(trace)[8]).startswith(ERROR)


def test_default_profile_reprompts_in_the_conversation_three_times(tmp_path):
    result, trace, _ = solve(tmp_path, "toi-dfs", *["I am not sure."] * 4, max_steps=1)
    assert [c.attempt for c in calls(trace)] == [0, 1, 2, 3]
    assert len(calls(trace)[3].messages) == 8  # system, prompt, then three (reply, reminder) pairs


# -- ToI-DFS ----------------------------------------------------------------------------

def test_dfs_rates_children_last_first_and_pushes_them_as_rated(tmp_path):
    replies = [acts("pick-up(b:default)", "pick-up(a:default)"),
               rating("sure"), rating("maybe"),  # holding a (the last child) first, then holding b
               acts("stack(b:default,a:default)", "put-down(b:default)"), rating("impossible"), rating("impossible")]
    result, trace, _ = solve(tmp_path, "toi-dfs", *replies, profile="paper", max_steps=2)
    got = calls(trace)
    assert "holding block a" in user_text(got[1]) and "holding block b" in user_text(got[2])
    # Pushed in the order rated, not sorted: holding b (maybe) is on top and popped next.
    assert "holding block b" in user_text(got[3])

    replies[3] = acts("stack(a:default,c:default)", "put-down(a:default)")
    _, trace, _ = solve(tmp_path, "toi-dfs", *replies, profile="paper", push="by_rating", max_steps=2)
    assert "holding block a" in user_text(calls(trace)[3])  # by_rating: the sure child is popped next


def test_dfs_checks_the_goal_on_the_stack_top_after_each_rating(tmp_path):
    # The goal child is rated first (it is last) and pushed: the start state is never rated.
    result, trace, _ = solve(tmp_path, "toi-dfs", acts("pick-up(a:default)", "pick-up(b:default)"),
                             rating("maybe"), rating("maybe"),
                             acts("put-down(a:default)", "stack(a:default,b:default)"), rating("maybe"),
                             profile="paper")
    assert result.success and purposes(trace) == ["propose", "rate", "rate", "propose", "rate"]
    # An impossible goal child is dropped, so the goal is missed.
    result, _, _ = solve(tmp_path, "toi-dfs", acts("pick-up(a:default)", "pick-up(b:default)"),
                         rating("maybe"), rating("maybe"),
                         acts("put-down(a:default)", "stack(a:default,b:default)"),
                         rating("impossible"), rating("impossible"),
                         acts("stack(b:default,a:default)", "put-down(b:default)"), rating("impossible"),
                         rating("impossible"), profile="paper", max_steps=3)
    assert not result.success


# -- ToI-BFS ----------------------------------------------------------------------------

def test_bfs_beam_is_the_best_children_only_and_a_goal_outside_it_is_missed(tmp_path):
    result, trace, _ = solve(
        tmp_path, "toi-bfs",
        acts("pick-up(a:default)", "pick-up(b:default)"), rating("sure"), rating("maybe"),
        acts("stack(a:default,b:default)", "put-down(a:default)"),   # holding a
        acts("put-down(b:default)", "stack(b:default,a:default)"),   # holding b
        # goal, start, start, b on a: the start takes both beam slots and the goal is missed
        rating("maybe"), rating("sure"), rating("sure"), rating("sure"),
        rating("maybe"), rating("maybe"),                            # holding c, twice (no cache)
        profile="paper", max_steps=3)
    assert not result.success and result.status == "step_limit"
    assert purposes(trace) == ["propose", "rate", "rate", "propose", "propose"] + ["rate"] * 6
    third = [c for c in calls(trace) if c.step == 2]
    assert [c.purpose for c in third] == ["rate", "rate"]  # the start offers only pick-up(c): skipped twice
    assert all("holding block c" in user_text(c) for c in third)
    assert result.wmq == 2 + 4 + 1

    # The default profile stops as soon as the goal child is generated.
    result, trace, _ = solve(tmp_path, "toi-bfs", acts("pick-up(a)", "pick-up(b)"), rating("sure"),
                             rating("maybe"), acts("stack(a,b)", "put-down(a)"), max_steps=3)
    assert result.success and result.wmq == 3


def test_bfs_failed_proposal_ends_the_phase_and_an_empty_phase_keeps_the_beam(tmp_path):
    bad = acts("stack(a:default,b:default)", "pick-up(a:default)")
    result, trace, _ = solve(tmp_path, "toi-bfs", *[bad] * 5, acts("pick-up(a:default)", "pick-up(b:default)"),
                             rating("sure"), rating("sure"), profile="paper", max_steps=2)
    got = calls(trace)
    assert purposes(trace) == ["propose"] * 6 + ["rate", "rate"]
    assert got[5].step == 1 and got[5].attempt == 0
    assert user_text(got[5]).startswith(ERROR)  # carried from the failed first iteration
    assert result.wmq == 2


# -- ReAct ---------------------------------------------------------------------------------

def act(action: str) -> str:
    return f"Think: go.\nAction: {action}"


def test_react_paper_reading_reprompts_without_wmq_and_plans_the_shortest_explored_path(tmp_path):
    replies = [act("unstack(a,b)"),                   # no :default suffix: re-prompt
               act("unstack(a:default, b:default)"),  # spaces are removed
               act("stack(a:default,b:default)"),     # back to the start
               act("unstack(a:default,b:default)"),   # known: free
               act("put-down(a:default)"), act("Finish"),  # Finish is not an action
               act("pick-up(b:default)"), act("stack(b:default,c:default)")]
    result, trace, model = run(tmp_path, "react", *replies, profile="paper")
    assert result.success and result.plan == PLAN and result.wmq == 5
    assert result.llm_calls == 8 and result.format_retries == 2 and result.invalid_queries == 0
    assert model.history[1].messages[-1]["content"].startswith(f"{ERROR} 'unstack(a,b)' is not one of")
    assert "- unstack(a:default,b:default)" in model.history[0].messages[-1]["content"]
    # The failed reply stays in the conversation; the re-prompt repeats the observation.
    assert model.history[1].messages[-2]["content"] == replies[0]

    result, _, _ = run(tmp_path, "react", *replies, profile="paper", plan="path")
    assert result.plan == ["unstack(a,b)", "stack(a,b)", "unstack(a,b)", "put-down(a)", "pick-up(b)", "stack(b,c)"]


def test_react_decision_is_spent_after_five_misses_and_its_error_opens_the_next(tmp_path):
    result, trace, model = run(tmp_path, "react", *[act("Finish")] * 5, act("unstack(a:default,b:default)"),
                               profile="paper", max_steps=2)
    assert result.status == "step_limit" and result.wmq == 1 and result.llm_calls == 6
    assert [c.attempt for c in calls(trace)] == [0, 1, 2, 3, 4, 0]
    assert model.history[5].messages[-1]["content"].startswith(f"{ERROR} 'Finish' is not one of")


# -- Boomerang -------------------------------------------------------------------------------

SEQ = "Think: ok.\nAction Sequence: "


def test_boomerang_paper_profile_is_the_paper_reading_with_the_goal_checked_at_the_end(tmp_path):
    spelled = ["unstack(a:default,b:default)", "put-down(a:default)", "pick-up(b:default)",
               "stack(b:default,c:default)"]
    past = SEQ + ", ".join(spelled + ["unstack(b:default,c:default)"])  # through the goal and out again
    result, _, model = run(tmp_path, "boomerang", past, SEQ + ", ".join(spelled), profile="paper")
    assert result.success and result.llm_calls == 2 and result.wmq == 5
    assert "- unstack(a:default,b:default)" in model.history[0].messages[-1]["content"]
    result, _, _ = run(tmp_path, "boomerang", past, profile="paper", stop_at_goal="true")
    assert result.success and result.llm_calls == 1 and result.wmq == 4
    result, _, _ = run(tmp_path, "boomerang", past, SEQ + ", ".join(spelled), parse="paper")
    assert result.llm_calls == 2  # parse=paper alone keeps its old meaning


# -- recorded runs: orders, translations, the command line ---------------------------------

def transcript_line(problem: str, **fields) -> str:
    import json

    return json.dumps({"problem": problem, **fields}) + "\n"


def test_recorded_order_from_a_transcripts_file_is_given_to_the_run(tmp_path):
    folder = tmp_path / "set"
    folder.mkdir()
    (folder / "p.pddl").write_text(PROBLEM)
    skip = {"kind": "ACTIONS PROPOSAL", "skip": True, "actions": ["unstack(a:default,b:default)", "pick-up(c:default)"]}
    transcripts = tmp_path / "runs.jsonl"
    transcripts.write_text(transcript_line("set/p.pddl", responses=[], calls=[skip]))
    problem = load_problem(folder / "p.pddl", DOMAINS / "blocksworld" / "domain.pddl")
    scripted("paper").enqueue(rating("impossible"), rating("impossible"))
    _, trace = run_planner(problem, "toi-dfs", RunOptions(
        budget=None, model="fake/paper", cache="off", planner_options={"profile": "paper"},
        action_order=f"recorded:{transcripts}"))
    assert [q.query.action for q in queries(trace)] == ["unstack(a,b)", "pick-up(c)"]  # not sorted
    assert trace.config.action_order == f"recorded:{transcripts}"
    with pytest.raises(UsageError, match="replay/ model"):
        run_planner(problem, "toi-dfs", RunOptions(model="fake/paper", action_order="recorded"))


def test_replay_model_serves_the_interleaved_translations_when_the_run_renders_with_the_model(tmp_path):
    from qplan.llm.recorded import answer

    path = tmp_path / "t.jsonl"
    path.write_text(transcript_line("set/p.pddl", responses=["r1", "r2"],
                                    responses_with_translations=["state", "goal", "r1", "r2"]))
    text = {"problem": "set/p.pddl", "call_index": 0, "render": "text"}
    assert answer(str(path), text) == "r1"
    assert answer(str(path), {**text, "render": "llm"}) == "state"
    assert answer(str(path), {**text, "render": "llm", "call_index": 2}) == "r1"


def test_cli_lists_the_profile_options_and_refuses_a_missing_profile(tmp_path):
    import json

    from typer.testing import CliRunner

    from qplan.cli.main import app

    runner = CliRunner()
    done = runner.invoke(app, ["planners", "--details", "--json"])
    assert done.exit_code == 0
    rows = {r["name"]: r for r in json.loads(done.stdout)}
    assert set(rows["toi-bfs"]["profiles"]["paper"]) >= {"beam_from", "goal_check", "offer"}
    assert rows["react-select"]["profiles"] == {}
    path = tmp_path / "p.pddl"
    path.write_text(PROBLEM)
    done = runner.invoke(app, ["solve", str(path), "--domain", str(DOMAINS / "blocksworld" / "domain.pddl"),
                               "--planner", "reflexion", "--model", "fake/x", "-o", "profile=paper"])
    assert done.exit_code == 2 and "reflexion has no paper profile" in done.output
