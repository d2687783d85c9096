"""Summaries of run results: one row per domain x planner x model, and success curves."""

from __future__ import annotations

import math
import statistics
from collections.abc import Iterable
from dataclasses import asdict, dataclass

from qplan.bench.report.reference import canonical_domain
from qplan.core.records import RunResult


def wilson(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval (95 % by default) of a success rate; (0, 1) for no runs."""
    if n <= 0:
        return 0.0, 1.0
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


@dataclass
class Row:
    domain: str
    planner: str
    model: str
    runs: int
    success: float
    mean_wmq: float
    median_wmq: float
    optimality: float | None
    mean_llm_calls: float
    mean_prompt_tokens: float
    mean_completion_tokens: float
    cost_usd: float | None
    budget: int | None
    # Over successful runs: plan length and total action cost (equal in unit-cost domains).
    mean_plan_length: float | None = None
    mean_plan_cost: float | None = None
    mean_wmq_capped: float | None = None  # failures counted at the budget, as the paper's main text
    success_low: float = 0.0  # Wilson 95 % interval of the success rate
    success_high: float = 1.0
    # Mean seconds per run inside the world model and waiting for the language model (None when
    # no run of the group measured them).
    mean_world_s: float | None = None
    mean_llm_s: float | None = None

    def as_dict(self) -> dict:
        return asdict(self)


def group_key(r: RunResult) -> tuple[str, str, str]:
    return (canonical_domain(r.domain), r.planner, r.model or "-")


def grouped(results: Iterable[RunResult], by_budget: bool = False) -> dict[tuple, list[RunResult]]:
    """Runs by (canonical domain, planner, model), and by budget too when ``by_budget``."""
    groups: dict[tuple, list[RunResult]] = {}
    for r in results:
        # Runs at another budget or under another accounting are never pooled.
        key = group_key(r) + ((-1 if r.budget is None else r.budget, r.accounting) if by_budget else ())
        groups.setdefault(key, []).append(r)
    return {k: groups[k] for k in sorted(groups)}


def capped_wmq(r: RunResult) -> int | None:
    """WMQ with a failure counted at the budget (None without a budget)."""
    if r.budget is None:
        return None
    return min(r.wmq, r.budget) if r.success else r.budget


def mixed_budgets(results: Iterable[RunResult]) -> bool:
    """Whether the runs were measured against more than one budget or accounting policy."""
    return len({(r.budget, r.accounting) for r in results}) > 1


def row(key: tuple[str, str, str], runs: list[RunResult]) -> Row:
    n = len(runs)
    known = [r for r in runs if r.optimal_length is not None]
    costs = [r.cost_usd for r in runs if r.llm_calls]
    budgets = {r.budget for r in runs}
    capped = [capped_wmq(r) for r in runs]
    wins = sum(r.success for r in runs)
    low, high = wilson(wins, n)
    return Row(
        domain=key[0], planner=key[1], model=key[2], runs=n,
        success=wins / n, success_low=low, success_high=high,
        mean_wmq_capped=None if any(c is None for c in capped) else sum(capped) / n,
        mean_wmq=sum(r.wmq for r in runs) / n,
        median_wmq=float(statistics.median(r.wmq for r in runs)),
        optimality=(sum(r.optimal for r in known) / len(known)) if known else None,
        mean_llm_calls=sum(r.llm_calls for r in runs) / n,
        mean_prompt_tokens=sum(r.prompt_tokens for r in runs) / n,
        mean_completion_tokens=sum(r.completion_tokens for r in runs) / n,
        cost_usd=None if any(c is None for c in costs) else sum(costs),
        budget=budgets.pop() if len(budgets) == 1 else None,
        mean_plan_length=_mean([r.plan_length for r in runs if r.success]),
        mean_plan_cost=_mean([r.plan_length if r.plan_cost is None else r.plan_cost for r in runs if r.success]),
        mean_world_s=_mean([r.world_s for r in runs if r.world_s is not None]),
        mean_llm_s=_mean([r.llm_s for r in runs if r.llm_s is not None]),
    )


def _mean(values: list[float]) -> float | None:
    return sum(values) / len(values) if values else None


def table(results: Iterable[RunResult]) -> list[Row]:
    """One row per domain x planner x model, and per budget when the results mix budgets."""
    results = list(results)
    return [row(key, runs) for key, runs in grouped(results, by_budget=mixed_budgets(results)).items()]


def success_curve(runs: list[RunResult], max_budget: int | None = None) -> list[tuple[int, float]]:
    """Success at budget B = solved with WMQ <= B, for B = 1 .. the run budget.

    Valid for planners that behave the same whatever budget remains (all of qplan's): a run
    with budget 20 that solved with 7 queries would also have solved with budget 7.
    """
    cap = max_budget if max_budget is not None else max((r.budget or 0) for r in runs)
    n = len(runs)
    return [(b, sum(1 for r in runs if r.status == "solved" and r.wmq <= b) / n) for b in range(1, cap + 1)]


def success_by_optimal_length(runs: list[RunResult]) -> list[tuple[int, float, int]]:
    lengths: dict[int, list[RunResult]] = {}
    for r in runs:
        if r.optimal_length is not None:
            lengths.setdefault(r.optimal_length, []).append(r)
    return [(n, sum(r.success for r in rs) / len(rs), len(rs)) for n, rs in sorted(lengths.items())]
