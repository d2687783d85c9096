import json

from qplan.core.plans import check_plan
from qplan.domains.load import load_problem
from qplan.domains.validate import parse_plan
from tests.conftest import DOMAINS

P1 = DOMAINS / "blocksworld" / "problems" / "p001.pddl"


def optimal_plan() -> list[str]:
    return json.loads((P1.parent / "meta.json").read_text())["problems"]["p001.pddl"]["optimal_plan"]


def test_parse_plan_skips_comments_times_and_line_debris():
    text = "; a plan\n(pick-up a)\\\n0.5: (stack a b) [1]\n\nput-down(c)  ; inline\n; cost = 3\n"
    plan = parse_plan(text)
    assert plan.actions == ["(pick-up a)", "(stack a b)", "put-down(c)"]
    assert plan.lines == [2, 3, 5]


def test_verdicts_valid_failing_step_and_unmet_goal():
    world = load_problem(P1).world
    plan = optimal_plan()
    assert check_plan(world, plan).valid
    short = check_plan(world, plan[:-1])
    assert not short.valid and short.failed_step is None and short.unmet_goals
    assert "goal not reached" in short.summary()
    broken = check_plan(world, [plan[0], plan[0]] + plan[1:])
    assert not broken.valid and broken.failed_step == 2 and "requires" in broken.reason
    assert broken.summary().startswith("invalid: step 2 ")
    unreadable = check_plan(world, ["((("])
    assert unreadable.failed_step == 1 and "cannot read" in unreadable.reason
