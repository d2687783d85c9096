import pytest

from qplan.core.errors import BudgetExhausted
from qplan.core.oracle import BudgetedOracle


def test_new_transition_is_charged_and_repeat_is_served_from_memory(line_world):
    oracle = BudgetedOracle(line_world, budget=10)
    first = oracle.query(0, "inc()")
    again = oracle.query(0, "INC")
    assert first.ok and first.charged and not first.cached and first.next_state == 1
    assert again.ok and again.cached and not again.charged and again.next_state == 1
    assert oracle.wmq == 1
    assert line_world.steps == 1  # the world model ran once
    assert oracle.repeated_queries == 1


def test_invalid_action_is_rejected_with_reason_and_not_charged(line_world):
    oracle = BudgetedOracle(line_world, budget=10)
    answer = oracle.query(0, "dec")
    assert not answer.ok and "not possible" in answer.error
    unreadable = oracle.query(0, "jump over")
    assert not unreadable.ok and "cannot read" in unreadable.error
    assert oracle.wmq == 0 and oracle.invalid_queries == 2
    assert line_world.steps == 0


def test_strict_policy_charges_repeats_and_invalid_actions(line_world):
    oracle = BudgetedOracle(line_world, budget=10, policy="strict")
    oracle.query(0, "inc")
    oracle.query(0, "inc")
    oracle.query(0, "dec")
    oracle.query(0, "???")
    assert oracle.wmq == 4
    assert oracle.trace.accounting == "strict"
    assert [e.response.charged for e in oracle.trace.queries()] == [True, True, True, True]


def test_budget_exhaustion_raises_at_the_query_past_the_budget(line_world):
    oracle = BudgetedOracle(line_world, budget=3)
    state = 0
    for _ in range(3):
        state = oracle.query(state, "inc").next_state
    assert oracle.wmq == 3 and oracle.remaining == 0
    # Free things stay free once the budget is spent.
    assert oracle.query(0, "inc").cached
    assert not oracle.query(0, "dec").ok
    with pytest.raises(BudgetExhausted):
        oracle.query(state, "inc")
    assert oracle.wmq == 3
    assert line_world.steps == 3  # the refused query never reached the world model


def test_strict_budget_counts_invalid_queries(line_world):
    oracle = BudgetedOracle(line_world, budget=2, policy="strict")
    oracle.query(0, "dec")
    oracle.query(0, "dec")
    with pytest.raises(BudgetExhausted):
        oracle.query(0, "inc")


def test_every_query_and_response_is_in_the_trace(line_world):
    oracle = BudgetedOracle(line_world, budget=None)
    rollout = oracle.rollout(["inc", "inc", "dec", "dec", "dec"])
    assert rollout.failed_index == 4 and rollout.actions == ["inc()", "inc()", "dec()", "dec()"]
    events = oracle.trace.queries()
    assert len(events) == 5
    assert [e.wmq_after for e in events] == [1, 2, 3, 4, 4]
    assert events[-1].response.error and events[-1].response.next_state_id is None
    # States are numbered by first appearance, deterministically.
    assert oracle.trace.states == [["at(0)"], ["at(1)"], ["at(2)"]]


def test_listener_sees_events_live(line_world):
    seen = []
    oracle = BudgetedOracle(line_world)
    oracle.subscribe(seen.append)
    oracle.query(0, "inc")
    oracle.note("done")
    assert [e.kind for e in seen] == ["query", "note"]


def test_unknown_policy_is_refused(line_world):
    with pytest.raises(ValueError, match="unknown accounting policy"):
        BudgetedOracle(line_world, policy="lenient")
