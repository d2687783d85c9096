"""``--dry-run`` estimates: the first prompt of each LLM planner on a few problems, counted
with the model's tokenizer, times the calls a run typically makes (the paper's Blocksworld
averages), priced from litellm's map. A rough guide, not a quote."""

from __future__ import annotations

from dataclasses import dataclass

from qplan.core.errors import QplanError
from qplan.planners import registry

# Mean LLM calls per Blocksworld run (the paper's table); planners it did not measure get 10.
TYPICAL_CALLS = {"boomerang": 5.69, "react": 13.69, "react-select": 13.69, "reflexion": 15.0, "toi-bfs": 39.58,
                 "toi-dfs": 28.32, "io": 1.0, "io-p": 1.0, "io-cot": 1.0, "io-cot-p": 1.0}
# Later calls carry history; this factor turns the first prompt into a mean prompt.
HISTORY_GROWTH = {"boomerang": 2.5, "react": 3.0, "react-select": 3.0, "reflexion": 3.0}
COMPLETION_TOKENS = 250
PAPER_STEPS = 20  # the decision limit behind TYPICAL_CALLS
# Model calls per decision at most (proposals, ratings, re-prompts for an unreadable reply):
# a decision limit below the paper's caps the calls a run can make.
CALLS_PER_STEP = {"toi-bfs": 2.0, "toi-dfs": 1.5, "reflexion": 1.2}


@dataclass
class Estimate:
    planner: str
    runs: int
    prompt_tokens: float
    completion_tokens: float
    cost_usd: float | None


class _Stop(QplanError):
    pass


def first_prompt_tokens(planner: str, problem_paths: list[str], domain_paths: list[str | None], model: str) -> float:
    """Mean token count of the planner's first request over the sample problems."""
    from qplan.bench.run import RunOptions, run_planner
    from qplan.domains.load import load_problem
    from qplan.llm.fake import scripted
    from qplan.llm.providers import import_litellm

    litellm = import_litellm()
    probe = scripted("__dry_run__")
    counts = []
    for path, domain in zip(problem_paths, domain_paths, strict=True):
        probe.history.clear()
        probe.default = _raise_stop
        run_planner(load_problem(path, domain), planner,
                    RunOptions(budget=None, model="fake/__dry_run__", cache="off"))
        if probe.history:
            try:
                counts.append(litellm.token_counter(model=model, messages=probe.history[0].messages))
            except Exception:
                counts.append(sum(len(m["content"]) for m in probe.history[0].messages) / 4)
    return sum(counts) / len(counts) if counts else 0.0


def _raise_stop(messages):
    raise _Stop("dry run: first request captured")


def calls_per_run(planner: str, max_steps: int | None) -> float:
    """The typical calls of a run of ``planner`` under a decision limit of ``max_steps``:
    the paper's mean, cut to what the limit allows (one-call planners are not limited)."""
    typical = TYPICAL_CALLS.get(planner, 10.0)
    if max_steps is None or typical <= 1.0:
        return typical
    return min(typical, max_steps * CALLS_PER_STEP.get(planner, 1.0))


def history_growth(planner: str, calls: float) -> float:
    """The mean prompt over the first: history grows with each call, so fewer calls carry less."""
    growth = HISTORY_GROWTH.get(planner, 1.0)
    typical = TYPICAL_CALLS.get(planner, 10.0)
    if typical <= 1.0 or calls >= typical:
        return growth
    return 1.0 + (growth - 1.0) * max(0.0, calls - 1.0) / (typical - 1.0)


def estimate(runs, model: str, max_steps: int | None = None) -> list[Estimate]:
    """Tokens and cost of ``runs`` with ``model``; ``max_steps`` is the bench's decision limit."""
    from qplan.llm.client import price

    out = []
    by_planner: dict[str, list] = {}
    for run in runs:
        if registry.spec(run.planner).needs_model:
            by_planner.setdefault(run.planner, []).append(run)
    for planner, planner_runs in by_planner.items():
        sample = planner_runs[:3]
        first = first_prompt_tokens(planner, [r.problem_path for r in sample], [r.domain_path for r in sample], model)
        calls = calls_per_run(planner, max_steps)
        prompt = first * calls * history_growth(planner, calls)
        completion = COMPLETION_TOKENS * calls
        per_run = price(model, int(prompt), int(completion))
        n = len(planner_runs)
        out.append(Estimate(planner, n, prompt * n, completion * n, None if per_run is None else per_run * n))
    return out
