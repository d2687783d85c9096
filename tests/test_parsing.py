"""How model answers are read: a table of realistic reply shapes."""

import pytest

from qplan.planners.parsing import (
    ParseError,
    paper_sequence,
    parse_action_list,
    parse_rating,
    parse_state_id,
)

NAMES = ["pick-up", "put-down", "stack", "unstack", "drive-truck", "fly-airplane", "load-truck", "move", "pick"]
SEQ = ("Action Sequence", "Actions", "Plan")
AB = ["unstack(a,b)", "put-down(a)"]


def norm(actions):
    out = []
    for a in actions:
        a = a.strip().lower().replace(":default", "").replace(" ", "")
        if a.startswith("("):
            parts = a.strip("()").split()
            a = f"{parts[0]}({','.join(parts[1:])})" if len(parts) > 1 else a
        out.append(a)
    return out


CASES = [
    ("Action Sequence: unstack(a,b), put-down(a)", AB),
    ("Action Sequence: unstack(a, b), put-down(a).", AB),
    ("action sequence: UNSTACK(A,B), PUT-DOWN(A)", AB),
    ("ACTION SEQUENCE:unstack(a,b),put-down(a)", AB),
    ("Action Sequence: unstack(a:default,b:default), put-down(a:default)", AB),
    ("Action Sequence: unstack(a:default, b:default), put-down(a:default)", AB),
    ("**Action Sequence:** unstack(a,b), put-down(a)", AB),
    ("### Action Sequence:\nunstack(a,b), put-down(a)", AB),
    ("Action Sequence:\n1. unstack(a,b)\n2. put-down(a)", AB),
    ("Action Sequence:\n1) unstack(a,b)\n2) put-down(a)", AB),
    ("Action Sequence:\n- unstack(a,b)\n- put-down(a)", AB),
    ("Action Sequence:\n* unstack(a,b)\n* put-down(a)", AB),
    ("Action Sequence:\n1. unstack(a,b) - lift a off b\n2. put-down(a) - set a on the table", AB),
    ("Action Sequence: `unstack(a,b)`, `put-down(a)`", AB),
    ("Action Sequence: (unstack a b), (put-down a)", ["(unstack a b)", "(put-down a)"]),
    ("Action Sequence:\n(unstack a b)\n(put-down a)", ["(unstack a b)", "(put-down a)"]),
    ("Action Sequence: (UNSTACK A B)(PUT-DOWN A)", ["(unstack a b)", "(put-down a)"]),
    ("Action Sequence: unstack a b, put-down a", ["unstack a b", "put-down a"]),
    ("Action Sequence: unstack(a,b) -> put-down(a)", AB),
    ("Action Sequence: unstack(a,b); put-down(a)", AB),
    ("Reflect: nothing yet.\nThink: free b first.\nAction Sequence: unstack(a,b), put-down(a)\n", AB),
    ("Think: my earlier Action Sequence: pick-up(b) failed.\nAction Sequence: unstack(a,b), put-down(a)", AB),
    ("Action Sequence: The plan that follows is:\n1. unstack(a,b),\n2. put-down(a).", AB),
    ("Action Sequence:\n\n```\nunstack(a,b)\nput-down(a)\n```", AB),
    ("Here is my answer.\n\nActions: unstack(a,b), put-down(a)", AB),
    ("Plan: unstack(a,b), put-down(a)", AB),
    ("Action Sequence: Step 1: unstack(a,b) Step 2: put-down(a)", AB),
    ("Action Sequence: unstack(a,b), then put-down(a)", AB),
    ("Action Sequence: drive-truck(t0,l0-1,l0-0,c0), fly-airplane(a0,l0-0,l1-0)",
     ["drive-truck(t0,l0-1,l0-0,c0)", "fly-airplane(a0,l0-0,l1-0)"]),
    ("Action Sequence: move(robot1,room1,room2), pick(robot1,ball2,room2,lgripper1)",
     ["move(robot1,room1,room2)", "pick(robot1,ball2,room2,lgripper1)"]),
    ("Action Sequence: unstack(a,b) (this frees block b), put-down(a)", AB),
    ("Action Sequence: fly(a)", ["fly(a)"]),  # unknown, kept so the world can refuse it with a reason
    ("  action sequence  :   unstack(a,b) ,  put-down(a)  ", AB),
]


@pytest.mark.parametrize("reply, expected", CASES)
def test_action_sequences_are_read_from_many_reply_shapes(reply, expected):
    assert norm(parse_action_list(reply, SEQ, NAMES)) == norm(expected)


@pytest.mark.parametrize("reply", [
    "I would unstack the top block first.",
    "Action Sequence:",
    "Action Sequence: the hand should first free the block below",
    "Action Sequence: Description of the world:",
    "",
])
def test_replies_without_actions_are_parse_errors(reply):
    with pytest.raises(ParseError):
        parse_action_list(reply, SEQ, NAMES)


@pytest.mark.parametrize("reply, expected", [
    ("Think: a is clear.\nAction: unstack(a,b)", "unstack(a,b)"),
    ("Action: **unstack(a, b)**", "unstack(a, b)"),
    ("action: (unstack a b)", "(unstack a b)"),
    ("Think: hmm\nAction:\nunstack(a,b)", "unstack(a,b)"),
])
def test_single_actions(reply, expected):
    assert parse_action_list(reply, ("Action",), NAMES)[0] == expected


@pytest.mark.parametrize("reply, expected", [
    ("Think: close.\nRating: sure", "sure"),
    ("Rating: Maybe.", "maybe"),
    ("**Rating:** impossible", "impossible"),
    ("Rating: certain", "sure"),
    ("Rating: <maybe>", "maybe"),
    ("Evaluation: unlikely", "impossible"),
    ("Rating:\nsure", "sure"),
])
def test_ratings(reply, expected):
    assert parse_rating(reply) == expected


@pytest.mark.parametrize("reply", ["Think: no idea", "Rating: excellent"])
def test_bad_ratings(reply):
    with pytest.raises(ParseError):
        parse_rating(reply)


def test_state_ids():
    assert parse_state_id("Think: back up.\nState: 3\nAction: unstack(a,b)") == 3
    assert parse_state_id("State: [12]") == 12
    with pytest.raises(ParseError):
        parse_state_id("State: the first one")


def test_paper_sequence_keeps_the_papers_quirks():
    assert paper_sequence("Action Sequence: stack(a:default, b:default), put-down(c:default)") == [
        "stack(a:default", "b:default)", "put-down(c:default)"]
    assert paper_sequence("Action Sequence: \n- unstack(a:default,d:default), \n- put-down(a:default)") == [
        "-unstack(a:default,d:default)", ""]
    assert paper_sequence("no marker here") == []
