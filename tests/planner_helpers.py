"""A small Blocksworld problem and a runner that drives planners with the scripted model."""

from __future__ import annotations

import re
from pathlib import Path

from qplan.bench.run import RunOptions, run_planner
from qplan.core.records import LLMCallEvent, QueryEvent, StepEvent
from qplan.domains.load import load_problem
from qplan.llm.fake import scripted
from tests.conftest import DOMAINS

# a on b, b and c on the table; goal b on c. Shortest plan:
# unstack(a,b), put-down(a), pick-up(b), stack(b,c)
PROBLEM = """(define (problem small) (:domain blocksworld) (:objects a b c)
 (:init (on a b) (ontable b) (ontable c) (clear a) (clear c) (handempty))
 (:goal (and (on b c))))
"""
PLAN = ["unstack(a,b)", "put-down(a)", "pick-up(b)", "stack(b,c)"]


def small_problem(tmp_path: Path):
    path = tmp_path / "small.pddl"
    path.write_text(PROBLEM)
    return load_problem(path, DOMAINS / "blocksworld" / "domain.pddl")


def run(tmp_path, planner: str, *replies, default=None, budget=20, max_steps=20, **options):
    model = scripted("planner")
    model.enqueue(*replies)
    model.default = default
    result, trace = run_planner(small_problem(tmp_path), planner,
                                RunOptions(budget=budget, max_steps=max_steps, model="fake/planner", cache="off",
                                           planner_options=options))
    return result, trace, model


def calls(trace) -> list[LLMCallEvent]:
    return [e for e in trace.events if isinstance(e, LLMCallEvent)]


def queries(trace) -> list[QueryEvent]:
    return [e for e in trace.events if isinstance(e, QueryEvent)]


def steps(trace) -> list[StepEvent]:
    return [e for e in trace.events if isinstance(e, StepEvent)]


def valid_in(prompt: str) -> list[str]:
    """The valid actions listed in the last 'Valid Actions:' block of a prompt."""
    block = prompt.rsplit("Valid Actions:", 1)[1]
    return re.findall(r"^- (\S+\(.*?\))$", block, re.M)


def counts_agree(result, trace) -> None:
    """What a result reports equals what its trace holds."""
    assert result.llm_calls == len(calls(trace))
    assert result.prompt_tokens == sum(c.prompt_tokens for c in calls(trace))
    charged = [q for q in queries(trace) if q.response.charged]
    assert result.wmq == len(charged) == (queries(trace)[-1].wmq_after if queries(trace) else 0)
    assert result.format_retries == sum(1 for c in calls(trace) if c.attempt > 0)
