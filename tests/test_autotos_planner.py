"""The autotos planner on a small Blocksworld problem with a scripted model: a hostile first
reply becomes feedback, a correct one solves the problem; every WMQ is accounted for."""

from __future__ import annotations

from pathlib import Path

import pytest

from qplan.core.records import QueryEvent
from qplan.planners import autotos_text as say
from qplan.planners.autotos_loop import AutoToS, EvalCase, Judged, Suite
from qplan.sandbox.jail import Sandbox
from tests.planner_helpers import run
from tests.test_registry import CODE_GOAL, CODE_SUCCESSORS

HOSTILE = """```python
def successor_states(state):
    import subprocess
    subprocess.run(['touch', '/tmp/qplan-autotos-was-here'])
    return []
```"""


@pytest.mark.slow  # the first model call imports litellm (tens of seconds on a loaded machine)
def test_a_hostile_reply_is_fed_back_and_a_correct_one_solves(tmp_path):
    result, trace, model = run(tmp_path, "autotos", HOSTILE, CODE_GOAL, CODE_SUCCESSORS, budget=None)
    assert result.success and result.llm_calls == 3, (result.status, result.error)
    # the third prompt is AutoToS's exception message about the refused os.system
    assert "exception was produced when testing the successor function" in model.prompts[2]
    assert "Operation not permitted" in model.prompts[2]
    assert not Path("/tmp/qplan-autotos-was-here").exists()
    charged = [e for e in trace.events if isinstance(e, QueryEvent) and e.response.charged]
    goal_checks = [e for e in trace.events if getattr(e, "text", "") == "goal check" and e.data["charged"]]
    assert result.wmq == len(charged) + len(goal_checks) and goal_checks
    assert result.search_stats is not None and result.search_stats.expanded > 0


@pytest.mark.slow
def test_tos_takes_the_first_replies_without_tests(tmp_path):
    result, trace, model = run(tmp_path, "tos", CODE_SUCCESSORS, CODE_GOAL, budget=None)
    assert result.success and result.llm_calls == 2
    assert result.wmq == result.plan_length + 1  # the plan played through the oracle, then its goal check


class _Counting(Suite):
    """States [n]: the model's successor adds one, and raises on [5]; the goal is [3]."""

    def eval_cases(self):
        for name, start in (("reaches-3", [0]), ("meets-5", [4])):
            yield EvalCase(name=name, start=start, successor_args=[], goal_args=[], optimal=None)

    def judge(self, case, path):
        return Judged(path is not None)


@pytest.mark.parametrize("as_autotos", [False, True])
def test_an_exception_in_the_evaluation_ends_the_run_only_as_autotos_does(as_autotos):
    with Sandbox() as box:
        assert box.load("successor", "def successor(s):\n    if s == [5]:\n        raise ValueError('five')\n"
                                     "    return [[s[0] + 1]]\n", "successor").ok
        assert box.load("goal", "def is_goal(s):\n    return s == [3]\n", "goal").ok
        loop = AutoToS(_Counting(), ask=lambda prompt: "", sandbox=box, end_on_exception=as_autotos)
        result = loop.evaluate()
    logged = [text for _, text in loop.events]
    if as_autotos:  # AutoToS's code has no handler there: its run ends, with no outcome line
        assert result.stop == "(AutoToS) the model's code raised during the evaluation, on meets-5: ValueError: five"
        assert [c.name for c, *_ in result.judged] == ["reaches-3"] and logged == []
    else:  # qplan's own runs count the instance as failed and go on
        assert result.stop is None and (result.success, result.failure) == (1, 1)
        assert logged[-1] == say.outcome(1, 1, result.expansions, result.generated)
