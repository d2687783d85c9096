"""Every LLM planner runs on IPC domains through the SAS+ world, with a scripted model.

The model answers every prompt with Fast Downward's plan in each marked form the planners
read, so the runs exercise the generic domain description and state text, action parsing and
the oracle on domains none of qplan's renderers knows.
"""

from __future__ import annotations

import pytest

from qplan.bench.run import RunOptions, run_planner
from qplan.core.fastdownward import run_fd
from qplan.domains.load import load_problem
from qplan.llm.fake import scripted
from qplan.planners import registry
from tests.conftest import ROOT

IPC = ROOT / "tests" / "data" / "ipc"
PROBLEMS = [IPC / "satellite" / "p01-pfile1.pddl", IPC / "miconic-simpleadl" / "s1-3.pddl",
            IPC / "psr-small" / "p01-s2-n1-l2-f50.pddl"]
# The planners that speak in qplan's own prompts; PlanBench's and AutoToS's planners use their
# papers' prompts and are run on other domains in their own test modules.
OWN_PROMPTS = {"planbench", "backprompt", "autotos", "tos"}
LLM_PLANNERS = [name for name, spec in registry.PLANNERS.items() if spec.needs_model and name not in OWN_PROMPTS]
# Planners that take the model's whole plan at once reach the goal with it.
WHOLE_PLAN = {"boomerang", "io", "io-cot"}


def _reply(plan: list[str]) -> str:
    ipc = ", ".join(plan)
    return (f"Thought: follow the plan.\nAction Sequence: {ipc}\nActions: {ipc}\nAction: {plan[0]}\n"
            f"Rating: sure\nState: unchanged\n")


@pytest.mark.parametrize("problem", PROBLEMS, ids=lambda p: p.parent.name)
def test_every_llm_planner_runs_on_an_ipc_domain(problem):
    loaded = load_problem(problem, world="sas")
    plan = run_fd(loaded.domain_path, problem).plan
    assert plan
    for planner in LLM_PLANNERS:
        model = scripted("ipc-smoke")
        model.queue.clear()
        model.history.clear()
        model.default = _reply(plan)
        result, trace = run_planner(load_problem(problem, world="sas"), planner,
                                    RunOptions(budget=40, max_steps=3, model="fake/ipc-smoke", cache="off"))
        assert result.status != "error", (planner, result.error)
        assert result.world_model == "sas"
        prompts = "\n".join(m["content"] for request in model.history for m in request.messages)
        assert "Actions (write them exactly in this form" in prompts, planner
        assert "by object:" in prompts, planner
        if planner in WHOLE_PLAN:
            assert result.success and result.plan == plan, planner


def test_action_names_with_underscores_survive_markdown_cleanup():
    from qplan.planners.parsing import parse_action_list

    text = "**Actions:** switch_on(instrument0,satellite0), _turn_to(satellite0,star5,phenomenon6)_"
    assert parse_action_list(text, ("Actions",), ["switch_on", "turn_to"]) == [
        "switch_on(instrument0,satellite0)", "turn_to(satellite0,star5,phenomenon6)"]
