"""Summaries of run results: one row per domain x planner x model, and success curves."""

from __future__ import annotations

import statistics
from collections.abc import Iterable
from dataclasses import asdict, dataclass

from qplan.core.records import RunResult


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

    def as_dict(self) -> dict:
        return asdict(self)


def group_key(r: RunResult) -> tuple[str, str, str]:
    return (r.domain, r.planner, r.model or "-")


def grouped(results: Iterable[RunResult]) -> dict[tuple[str, str, str], list[RunResult]]:
    groups: dict[tuple[str, str, str], list[RunResult]] = {}
    for r in results:
        groups.setdefault(group_key(r), []).append(r)
    return {k: groups[k] for k in sorted(groups)}


def row(key: tuple[str, str, str], runs: list[RunResult]) -> Row:
    n = len(runs)
    known = [r for r in runs if r.optimal_length is not None]
    costs = [r.cost_usd for r in runs if r.llm_calls]
    budgets = {r.budget for r in runs}
    return Row(
        domain=key[0], planner=key[1], model=key[2], runs=n,
        success=sum(r.success for r in runs) / n,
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
    )


def _mean(values: list[float]) -> float | None:
    return sum(values) / len(values) if values else None


def table(results: Iterable[RunResult]) -> list[Row]:
    """One row per domain x planner x model x budget x accounting: runs measured against
    different budgets are never pooled."""
    groups: dict[tuple, list[RunResult]] = {}
    for r in results:
        groups.setdefault((*group_key(r), r.budget, r.accounting), []).append(r)
    order = sorted(groups, key=lambda k: (k[:3], -1 if k[3] is None else k[3], k[4]))
    return [row(key[:3], groups[key]) for key in order]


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
