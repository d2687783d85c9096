"""docs/plugins.md: its world model and planner run as written, and each stays under 60 lines."""

from __future__ import annotations

import re

from tests.conftest import ROOT

DOC = ROOT / "docs" / "plugins.md"


def blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", DOC.read_text(), re.S)


def test_the_world_model_and_the_planner_fit_in_60_lines_each():
    world, planner, _usage = blocks()
    assert "class GridWorld" in world and "class IterativeDeepening" in planner
    assert len(world.strip().splitlines()) < 60 and len(planner.strip().splitlines()) < 60


def test_the_docs_code_runs_and_plans_through_the_oracle():
    namespace: dict = {"__name__": "docs_plugins"}
    for code in blocks():
        exec(compile(code, str(DOC), "exec"), namespace)  # the usage block asserts its own result
    result = namespace["result"]
    assert result.success and result.plan_length == 6 and result.wmq > 6
    from qplan.core.plans import check_plan

    assert check_plan(namespace["GridWorld"](), result.plan).valid
