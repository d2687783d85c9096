"""The world model grounded by Fast Downward's translator (``--world sas``)."""

from __future__ import annotations

import json
import random
import subprocess
import sys
import textwrap

import pytest

from qplan.core.errors import ActionSyntaxError, InvalidAction, PDDLError, UsageError
from qplan.domains.backends import open_pddl_world
from qplan.domains.load import load_problem
from qplan.domains.pddl.world import PDDLWorld
from qplan.domains.sas.translate import KEEP_OPTIONS, read_sas
from qplan.domains.sas.world import SASWorld
from tests.conftest import DOMAINS, PLANBENCH, ROOT

SHIPPED = [(DOMAINS / d / "domain.pddl", DOMAINS / d / "problems" / p)
           for d in ("blocksworld", "gripper", "grippers", "logistics") for p in ("p001.pddl", "p057.pddl")]
PLANBENCH_CASES = [(PLANBENCH / d / "domain.pddl", PLANBENCH / d / "generated_basic" / p)
                   for d, p in (("blocksworld", "instance-2.pddl"), ("blocksworld", "instance-377.pddl"),
                                ("logistics", "instance-3.pddl"), ("logistics", "instance-41.pddl"))]


def _walk_and_compare(domain, problem, seed: int, steps: int = 25) -> int:
    gym, sas = PDDLWorld.from_files(domain, problem), SASWorld.from_files(domain, problem)
    rng = random.Random(seed)
    g, s = gym.initial_state(), sas.initial_state()
    compared = 0
    for _ in range(steps):
        assert gym.state_facts(g) == sas.state_facts(s)
        assert gym.is_goal(g) == sas.is_goal(s)
        assert gym.unmet_goals(g) == sas.unmet_goals(s)
        actions = list(gym.valid_actions(g))
        assert actions == list(sas.valid_actions(s))
        if not actions:
            break
        action = rng.choice(actions)
        g, s = gym.step(g, action), sas.step(s, action)
        compared += 1
    return compared


@pytest.mark.parametrize("domain,problem", SHIPPED, ids=lambda p: f"{p.parent.parent.name}/{p.name}")
def test_agrees_with_pddlgym_on_shipped_domains(domain, problem):
    assert sum(_walk_and_compare(domain, problem, seed) for seed in (1, 2)) == 50


@pytest.mark.parametrize("domain,problem", PLANBENCH_CASES, ids=lambda p: p.name)
def test_agrees_with_pddlgym_on_planbench(domain, problem):
    if not PLANBENCH.exists():
        pytest.skip(f"{PLANBENCH} is absent: the PlanBench files live in ../shared beside the checkout")
    assert sum(_walk_and_compare(domain, problem, seed) for seed in (1, 2)) == 50


def test_auto_keeps_pddlgym_where_it_reads_and_sas_is_a_choice():
    problem = DOMAINS / "logistics" / "problems" / "p001.pddl"
    assert load_problem(problem).backend == "pddlgym"
    loaded = load_problem(problem, world="sas")
    assert loaded.backend == "sas" and isinstance(loaded.world, SASWorld)
    with pytest.raises(UsageError, match="unknown world model"):
        load_problem(problem, world="gym")


# -- PDDL that the pddlgym world refuses -------------------------------------------

ADL_DOMAIN = """
(define (domain lamps)
  (:requirements :typing :negative-preconditions :equality :conditional-effects :derived-predicates)
  (:types lamp room)
  (:predicates (on ?l - lamp) (in ?l - lamp ?r - room) (lit ?r - room) (broken ?l - lamp) (linked ?a ?b - lamp))
  (:derived (lit ?r - room) (exists (?l - lamp) (and (in ?l ?r) (on ?l))))
  (:action switch
    :parameters (?a ?b - lamp)
    :precondition (and (not (= ?a ?b)) (not (on ?a)) (not (broken ?a)))
    :effect (and (on ?a) (when (linked ?a ?b) (on ?b))))
  (:action smash
    :parameters (?a - lamp)
    :precondition (on ?a)
    :effect (and (broken ?a) (not (on ?a)))))
"""

ADL_PROBLEM = """
(define (problem two-rooms) (:domain lamps)
  (:objects l1 l2 l3 - lamp kitchen hall - room)
  (:init (in l1 kitchen) (in l2 hall) (in l3 hall) (linked l1 l2))
  (:goal (and (lit kitchen) (lit hall) (not (on l3)))))
"""


@pytest.fixture
def adl(tmp_path):
    (tmp_path / "domain.pddl").write_text(ADL_DOMAIN)
    (tmp_path / "p.pddl").write_text(ADL_PROBLEM)
    return tmp_path / "domain.pddl", tmp_path / "p.pddl"


def test_auto_falls_back_to_the_translator_for_adl(adl):
    with pytest.raises(PDDLError):
        PDDLWorld.from_files(*adl)
    world = open_pddl_world(*adl)
    assert world.backend == "sas"


def test_conditional_effects_equality_negative_preconditions_and_axioms(adl):
    world = SASWorld.from_files(*adl)
    state = world.initial_state()
    # Equality: switch(l1,l1) is never possible; negative preconditions gate the rest.
    assert "switch(l1,l1)" not in world.valid_actions(state)
    assert "switch(l1,l2)" in world.valid_actions(state)
    assert world.unmet_goals(state) == ["lit(kitchen)", "lit(hall)"]
    after = world.step(state, "switch(l1,l2)")  # the conditional effect switches the linked l2 on too
    facts = world.state_facts(after)
    assert "on(l1)" in facts and "on(l2)" in facts and "on(l3)" not in facts
    assert "lit(kitchen)" in facts and "lit(hall)" in facts  # derived predicates hold
    assert world.is_goal(after)
    other = world.step(state, "switch(l1,l3)")  # not linked: only l1
    assert "on(l3)" not in world.state_facts(other) and "lit(hall)" not in world.state_facts(other)
    with pytest.raises(InvalidAction, match=r"requires not on\(l1\)"):
        world.step(after, "switch(l1,l3)")
    smashed = world.step(after, "smash(l2)")
    assert "lit(hall)" not in world.state_facts(smashed)  # axioms are recomputed after each step
    lit_again = world.step(world.step(smashed, "switch(l3,l1)"), "smash(l3)")
    assert world.unmet_goals(lit_again) == ["lit(hall)"]


def test_action_strings_canonical_ipc_and_paper_forms(adl):
    world = SASWorld.from_files(*adl)
    assert world.parse_action("(switch l1 l2)") == "switch(l1,l2)"
    assert world.parse_action("Switch(L1, L2)") == "switch(l1,l2)"
    assert world.paper_action_form("switch(l1,l2)") == "switch(l1:lamp,l2:lamp)"
    with pytest.raises(ActionSyntaxError, match="unknown action 'fly'"):
        world.parse_action("(fly a b)")
    with pytest.raises(ActionSyntaxError, match="takes 2 arguments"):
        world.parse_action("switch(l1)")
    state = world.initial_state()
    with pytest.raises(InvalidAction, match="unknown object l9"):
        world.step(state, "switch(l1,l9)")
    with pytest.raises(InvalidAction, match="kitchen is a room, and b must be a lamp"):
        world.step(state, "switch(l1,kitchen)")


def test_generic_rendering_groups_facts_by_object(adl):
    world = SASWorld.from_files(*adl)
    after = world.step(world.initial_state(), "switch(l1,l2)")
    text = world.describe_state(after)
    assert "l1 (lamp): in(l1,kitchen), linked(l1,l2), on(l1)." in text.splitlines()
    assert "hall (room): lit(hall)." in text.splitlines()
    goal = world.describe_goal()
    assert "l3 (lamp): not on(l3)." in goal.splitlines() and "kitchen (room): lit(kitchen)." in goal.splitlines()
    domain = world.describe_domain()
    assert "- switch(a,b) where a is a lamp, b is a lamp" in domain
    assert "on(b) when linked(a,b)" in domain


COST_DOMAIN = """
(define (domain roads) (:requirements :typing :action-costs)
  (:types place) (:predicates (at ?p - place) (road ?a ?b - place))
  (:functions (total-cost) - number (length ?a ?b - place) - number)
  (:action go :parameters (?a ?b - place) :precondition (and (at ?a) (road ?a ?b))
    :effect (and (not (at ?a)) (at ?b) (increase (total-cost) (length ?a ?b)))))
"""
COST_PROBLEM = """
(define (problem trip) (:domain roads) (:objects x y z - place)
  (:init (at x) (road x y) (road y z) (road x z) (= (length x y) 2) (= (length y z) 3) (= (length x z) 9)
         (= (total-cost) 0))
  (:goal (at z)) (:metric minimize (total-cost)))
"""


def test_action_costs_give_the_plan_cost_beside_its_length(tmp_path):
    (tmp_path / "domain.pddl").write_text(COST_DOMAIN)
    (tmp_path / "trip.pddl").write_text(COST_PROBLEM)
    world = SASWorld.from_files(tmp_path / "domain.pddl", tmp_path / "trip.pddl")
    assert world.plan_cost(["go(x,y)", "go(y,z)"]) == 5 and world.plan_cost(["go(x,z)"]) == 9
    out = subprocess.run([sys.executable, "-m", "qplan", "solve", str(tmp_path / "trip.pddl"), "--planner",
                          "classical:astar-lmcut", "--json"], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    # The optimal plan is the cheaper, longer one; WMQ stays a count of states.
    assert result["plan"] == ["go(x,y)", "go(y,z)"]
    assert (result["plan_length"], result["plan_cost"], result["world_model"]) == (2, 5, "sas")


@pytest.mark.parametrize("text,needle", [
    ("(:action a :parameters () :precondition (> (fuel) 1) :effect (done))", ":numeric-fluents"),
    ("(:action a :parameters () :effect (and (done) (decrease (fuel) 1)))", ":numeric-fluents"),
    ("(:durative-action a :parameters () :duration (= ?duration 1) :condition () :effect (at end (done)))",
     ":durative-actions"),
])
def test_numeric_and_temporal_pddl_are_refused_with_file_and_line(tmp_path, text, needle):
    domain = tmp_path / "domain.pddl"
    domain.write_text(f"(define (domain d)\n (:predicates (done))\n (:functions (fuel))\n {text})\n")
    problem = tmp_path / "p.pddl"
    problem.write_text("(define (problem p) (:domain d) (:init) (:goal (done)))")
    with pytest.raises(PDDLError) as info:
        open_pddl_world(domain, problem)
    message = str(info.value)
    assert message.startswith(f"{domain}:4: ") and needle in message and "\n" not in message


def test_cli_refuses_unsupported_pddl_in_one_line(tmp_path):
    domain = tmp_path / "domain.pddl"
    domain.write_text("(define (domain d)\n (:requirements :strips :numeric-fluents)\n (:predicates (done))\n"
                      " (:action a :parameters () :effect (done)))\n")
    problem = tmp_path / "p.pddl"
    problem.write_text("(define (problem p) (:domain d) (:init) (:goal (done)))")
    out = subprocess.run([sys.executable, "-m", "qplan", "solve", str(problem), "--planner", "bfs"],
                         capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert out.returncode == 2
    assert out.stderr.strip().count("\n") == 0
    assert f"{domain}:2:" in out.stderr and ":numeric-fluents" in out.stderr


def test_translator_options_are_the_ones_that_keep_pddl_actions(tmp_path):
    """Without the keep options the translator drops PDDL's no-op actions (drive t0 l0 l0)."""
    domain, problem = DOMAINS / "logistics" / "domain.pddl", DOMAINS / "logistics" / "problems" / "p001.pddl"

    def operators(*options):
        sas = tmp_path / "out.sas"
        subprocess.run([sys.executable, "-m", "fast_downward.translate", str(domain), str(problem),
                        "--sas-file", str(sas), *options], capture_output=True, check=True, cwd=tmp_path)
        return {op.name for op in read_sas(sas.read_text()).operators}

    kept, default = operators(*KEEP_OPTIONS), operators()
    assert "drive-truck t0 l0-0 l0-0 c0" in kept and "drive-truck t0 l0-0 l0-0 c0" not in default
    gym = PDDLWorld.from_files(domain, problem)
    assert {op.text for op in gym.operators} <= {f"{n.split()[0]}({','.join(n.split()[1:])})" for n in kept}


def test_a_problem_the_translator_proves_unsolvable_is_refused_clearly(tmp_path):
    domain = tmp_path / "domain.pddl"
    domain.write_text(textwrap.dedent("""
        (define (domain d) (:requirements :strips) (:predicates (p) (q))
          (:action a :parameters () :precondition (p) :effect (q)))"""))
    problem = tmp_path / "p.pddl"
    problem.write_text("(define (problem p) (:domain d) (:init) (:goal (q)))")
    with pytest.raises(PDDLError, match="trivial task"):
        SASWorld.from_files(domain, problem)


@pytest.mark.slow
def test_sas_world_agrees_with_val_on_recorded_planbench_plans():
    """A seeded sample of PlanBench's recorded LLM plans: the SAS+ world's verdict is VAL's."""
    if not PLANBENCH.exists():
        pytest.skip(f"{PLANBENCH} is absent: the PlanBench files live in ../shared beside the checkout")
    from qplan.core.plans import check_plan
    from qplan.domains.validate import parse_plan
    from tests.test_val_agreement import RECORDED_WRONG, SOURCES

    rng = random.Random(12)
    checked = {True: 0, False: 0}
    for filename, folder in SOURCES:
        rows = [json.loads(line) for line in (PLANBENCH / "val_verdicts" / filename).read_text().splitlines()]
        rows = [r for r in rows if (filename, r["instance"], r["model"]) not in RECORDED_WRONG]
        worlds: dict = {}
        domain = PLANBENCH / folder.split("/")[0] / "domain.pddl"
        for record in rng.sample(rows, 40):
            path = PLANBENCH / folder / record["instance"]
            world = worlds.get(path) or worlds.setdefault(path, SASWorld.from_files(domain, path))
            verdict = check_plan(world, parse_plan(record["plan"]).actions)
            assert verdict.valid == record["val_valid"], (filename, record["instance"], record["model"])
            checked[verdict.valid] += 1
    assert checked[True] > 10 and checked[False] > 10


def _many_blocks(tmp_path, count: int):
    names = [f"b{i}" for i in range(count)]
    init = " ".join(f"(ontable {n}) (clear {n})" for n in names)
    path = tmp_path / f"blocks{count}.pddl"
    path.write_text(f"(define (problem many) (:domain blocksworld) (:objects {' '.join(names)})\n"
                    f"(:init (handempty) {init})\n(:goal (and (on b0 b1))))\n")
    return path


def test_translation_of_a_huge_problem_stops_at_the_deadline_in_one_line(tmp_path):
    from typer.testing import CliRunner

    from qplan.cli.main import app

    big = _many_blocks(tmp_path, 700)
    result = CliRunner().invoke(app, ["solve", str(big), "--domain", str(DOMAINS / "blocksworld" / "domain.pddl"),
                                      "--world", "sas", "--planner", "bfs", "--budget", "5", "--deadline", "1"])
    assert result.exit_code == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "stopped at the --deadline of 1 s" in lines[0] and str(big) in lines[0], lines


@pytest.mark.slow
def test_translation_stops_at_the_memory_limit(tmp_path):
    from qplan.domains.bounds import Clock, LoadLimitError
    from qplan.domains.sas.translate import translate

    big = _many_blocks(tmp_path, 700)
    # The translator's own cap (its child process's address space), whatever this process uses;
    # the time limit only keeps the test short should the cap not bite.
    clock = Clock(deadline_s=60, ends=None, memory_mb=100)
    with pytest.raises(LoadLimitError, match="translator\\) stopped at the memory limit of 100 MB"):
        translate(DOMAINS / "blocksworld" / "domain.pddl", big, timeout_s=60, clock=clock)
