import csv

import pytest

from qplan.bench.run import RunOptions, run_planner
from qplan.core.fastdownward import run_fd
from qplan.domains.load import load_problem
from qplan.planners import registry
from tests.conftest import DOMAINS, SHARED, need_shared, unsolvable_problem

PROBLEM = DOMAINS / "blocksworld" / "problems" / "p001.pddl"


def test_registry_has_all_nine_configs_and_the_default():
    for search in ("astar", "wastar", "gbfs"):
        for heuristic in ("lmcut", "ff", "cg"):
            spec = registry.spec(f"classical:{search}-{heuristic}")
            assert spec.preset == {"search": search, "heuristic": heuristic}
            assert not spec.needs_model
    assert registry.spec("classical").preset == {"search": "gbfs", "heuristic": "lmcut"}
    assert registry.spec("Classical:ASTAR-LMCUT").name == "classical:astar-lmcut"


def test_unknown_planner_suggests_a_close_name():
    from qplan.core.errors import UnknownPlannerError

    with pytest.raises(UnknownPlannerError, match="did you mean classical:astar-lmcut"):
        registry.spec("classical:astar-lmcu")


@pytest.mark.parametrize("name", [n for n in registry.PLANNERS if n.startswith("classical")])
def test_every_classical_config_returns_a_valid_plan_and_counts(name):
    loaded = load_problem(PROBLEM)
    result, trace = run_planner(loaded, name, RunOptions(budget=1000))
    assert result.status == "solved" and result.success
    stats = result.search_stats
    assert stats is not None and stats.evaluated >= 1 and stats.generated >= stats.expanded
    assert result.wmq == stats.evaluated - 1
    assert result.plan_length == len(result.plan) >= loaded.optimal_length
    assert trace.events and trace.events[0].kind == "note"


def test_astar_lmcut_finds_optimal_length():
    loaded = load_problem(PROBLEM)
    result, _ = run_planner(loaded, "classical:astar-lmcut", RunOptions(budget=None))
    assert result.plan_length == loaded.optimal_length
    assert result.optimal


def test_count_past_budget_is_not_a_success():
    loaded = load_problem(PROBLEM)
    result, _ = run_planner(loaded, "classical:astar-blind", RunOptions(budget=1))
    assert result.wmq > 1
    # Fast Downward is stopped once it has spent the budget, so it returns no plan.
    assert result.status == "budget_exhausted" and not result.success and result.plan == []


def test_unsolvable_problem_ends_with_no_plan(tmp_path):
    problem = unsolvable_problem(tmp_path)
    result, _ = run_planner(load_problem(problem), "classical")
    assert result.status == "no_plan" and not result.success and result.plan == []


@pytest.mark.slow
def test_wmq_matches_the_papers_recorded_classical_run():
    """The paper's 'fd' run is A*+LM-cut: its edges expanded equal evaluated states - 1."""
    runs = need_shared(SHARED / "paper_runs")
    rows = list(csv.DictReader(open(runs / "classical__13-09-20-fd-full__results.csv")))[:25]
    base = SHARED / "planbench" / "blocksworld"
    for row in rows:
        name = row["instance"]
        path = base / ("generated_basic_3/" + name[2:] if name.startswith("3_") else "generated_basic/" + name)
        result = run_fd(base / "domain.pddl", path.with_suffix(".pddl"), "astar", "lmcut")
        assert result.evaluated - 1 == int(row["total_edges_expanded"]), name
        assert len(result.plan) == int(row["optimal_length"]), name
