import pytest

from qplan.core.actions import format_action, split_action, to_ipc
from qplan.core.errors import ActionSyntaxError


@pytest.mark.parametrize(
    "text, expected",
    [
        ("unstack(a,b)", ("unstack", ("a", "b"))),
        ("UNSTACK(A, B)", ("unstack", ("a", "b"))),
        ("unstack( a , b )", ("unstack", ("a", "b"))),
        ("unstack(a:default,b:default)", ("unstack", ("a", "b"))),
        ("unstack(a:default, b:default).", ("unstack", ("a", "b"))),
        ("(unstack a b)", ("unstack", ("a", "b"))),
        ("( Unstack  A  B )", ("unstack", ("a", "b"))),
        ("unstack a b", ("unstack", ("a", "b"))),
        ("drive-truck(t0,l0-1,l0-0,c0)", ("drive-truck", ("t0", "l0-1", "l0-0", "c0"))),
        ("(handempty)", ("handempty", ())),
        ("noop()", ("noop", ())),
    ],
)
def test_split_action_accepts_the_usual_spellings(text, expected):
    assert split_action(text) == expected


@pytest.mark.parametrize("text", ["", "()", "stack(a,b", "stack((a),b)", "1. stack", "stack(a;b)"])
def test_split_action_rejects_non_actions(text):
    with pytest.raises(ActionSyntaxError):
        split_action(text)


def test_format_and_ipc():
    assert format_action("stack", ("a", "b")) == "stack(a,b)"
    assert to_ipc("stack(a,b)") == "(stack a b)"
    assert to_ipc("(STACK A B)") == "(stack a b)"
