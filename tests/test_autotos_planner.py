"""The autotos planner on a small Blocksworld problem with a scripted model: a hostile first
reply becomes feedback, a correct one solves the problem; every WMQ is accounted for."""

from __future__ import annotations

from pathlib import Path

import pytest

from qplan.core.records import QueryEvent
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
