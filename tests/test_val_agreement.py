"""Our validator against KCL's VAL on every recorded LLM plan of PlanBench (13,780 plans)."""

import json
from concurrent.futures import ThreadPoolExecutor

import pytest

from qplan.core.plans import check_plan
from qplan.domains.load import load_problem
from qplan.domains.validate import parse_plan, run_val
from tests.conftest import DOMAINS

SOURCES = [
    ("blocksworld.jsonl", "blocksworld/generated_basic"),
    ("blocksworld_3.jsonl", "blocksworld/generated_basic_3"),
    ("logistics.jsonl", "logistics/generated_basic"),
]
# Replayed by hand, these two plans are valid; the recorded field says otherwise.
RECORDED_WRONG = {("blocksworld.jsonl", "instance-428.pddl", "gemini-1.5-flash"),
                  ("blocksworld.jsonl", "instance-435.pddl", "gemini-1.5-flash")}


def test_val_binary_runs_on_a_known_plan(tmp_path):
    loaded = load_problem(DOMAINS / "blocksworld" / "problems" / "p001.pddl")
    meta = json.loads((DOMAINS / "blocksworld" / "problems" / "meta.json").read_text())
    plan = meta["problems"]["p001.pddl"]["optimal_plan"]
    assert run_val(loaded.domain_path, loaded.problem_path, plan).valid
    assert not run_val(loaded.domain_path, loaded.problem_path, plan[:-1]).valid
    assert not run_val(loaded.domain_path, loaded.problem_path, ["fly(a,b)"]).valid


@pytest.mark.slow
def test_validator_agrees_with_val_on_every_recorded_plan(planbench):
    rows = []
    for filename, folder in SOURCES:
        for line in (planbench / "val_verdicts" / filename).read_text().splitlines():
            record = json.loads(line)
            rows.append((filename, planbench / folder / record["instance"], record))
    assert len(rows) == 13_780
    # The same plan for the same problem gets the same verdict from either validator, so each
    # distinct (problem, plan) pair is checked once and its verdicts are given to all its rows.
    plans = {row[1]: {} for row in rows}
    for _, path, record in rows:
        plans[path].setdefault(tuple(parse_plan(record["plan"]).actions), None)

    def check(path):
        problem = load_problem(path)
        for actions in plans[path]:
            # One plan per run of Validate: given several plan files, VAL's verdicts on later plans
            # were seen to differ from checking each alone.
            plans[path][actions] = (check_plan(problem.world, list(actions)).valid,
                                    run_val(problem.domain_path, problem.problem_path, list(actions)).valid)

    with ThreadPoolExecutor(max_workers=4) as pool:
        list(pool.map(check, sorted(plans)))
    assert sum(map(len, plans.values())) > 9000  # duplicates are a third of the rows, not most
    outcomes = [(f, r, *plans[path][tuple(parse_plan(r["plan"]).actions)]) for f, path, r in rows]
    disagreements = [(f, r["instance"], r["model"]) for f, r, ours, val in outcomes if ours != val]
    assert disagreements == []
    recorded_off = {(f, r["instance"], r["model"]) for f, r, _, val in outcomes if val != r["val_valid"]}
    assert recorded_off == RECORDED_WRONG
    valid_count = sum(val for *_, val in outcomes)
    assert 4000 < valid_count < 6000  # both verdicts occur in quantity
