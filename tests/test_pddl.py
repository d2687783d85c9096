import random
from pathlib import Path

import pytest

from qplan.core.errors import ActionSyntaxError, InputFileError, InvalidAction, PDDLError
from qplan.core.oracle import BudgetedOracle
from qplan.domains.load import find_domain, known_optimal_length, load_problem
from qplan.domains.pddl.task import load_domain, parse_domain, parse_problem
from qplan.domains.pddl.world import PDDLWorld
from tests.conftest import DOMAINS, SHARED, need_shared
from tests.search_helpers import strips_successor

BW = DOMAINS / "blocksworld"


def shipped(domain: str, index: int = 1) -> Path:
    return DOMAINS / domain / "problems" / f"p{index:03d}.pddl"


def test_load_finds_domain_in_parent_and_optimal_length_in_meta():
    loaded = load_problem(shipped("blocksworld"))
    assert loaded.domain_path == BW / "problems" / ".." / "domain.pddl" or loaded.domain_path.name == "domain.pddl"
    assert loaded.key == "problems/p001.pddl"
    assert isinstance(loaded.optimal_length, int) and loaded.optimal_length >= 4


def test_missing_domain_is_a_clear_error(tmp_path):
    problem = tmp_path / "deep" / "p.pddl"
    problem.parent.mkdir()
    problem.write_text("(define (problem p) (:domain d) (:objects) (:init) (:goal (and)))")
    with pytest.raises(InputFileError, match="no domain.pddl"):
        find_domain(problem)


def test_valid_actions_and_transitions_match_pddlgym_on_random_walks():
    """Our grounding lists exactly the actions pddlgym accepts, with the same successors."""
    for domain in ("blocksworld", "gripper", "grippers", "logistics"):
        world = load_problem(shipped(domain, 3)).world
        rng = random.Random(domain)
        state = world.initial_state()
        for _ in range(25):
            valid = world.valid_actions(state)
            assert valid == tuple(sorted(valid))
            for op in rng.sample(world.operators, min(8, len(world.operators))):
                if op.text in valid:
                    assert world.step(state, op.text) == strips_successor(world, state, op.text)
                else:
                    with pytest.raises(InvalidAction):
                        world.step(state, op.text)
            action = rng.choice(valid)
            state = world.step(state, action)


def test_pddlgym_rejects_what_our_preconditions_reject():
    """Bypass our own check to be sure the transition really is pddlgym's."""
    world = load_problem(shipped("blocksworld")).world
    state = world.initial_state()
    invalid = next(op for op in world.operators if not op.applicable(state))
    with pytest.raises(InvalidAction):
        world._pddlgym_step(state, invalid)


def test_action_parsing_is_tolerant_but_checks_names_and_arity():
    world = load_problem(shipped("blocksworld")).world
    assert world.parse_action("(UNSTACK A B)") == "unstack(a,b)"
    assert world.parse_action("unstack(a:default, b:default)") == "unstack(a,b)"
    with pytest.raises(ActionSyntaxError, match="unknown action"):
        world.parse_action("the block a")
    with pytest.raises(ActionSyntaxError, match="takes 2 arguments"):
        world.parse_action("stack(a)")


def test_unknown_object_is_refused_with_reason():
    world = load_problem(shipped("blocksworld")).world
    oracle = BudgetedOracle(world)
    answer = oracle.query(world.initial_state(), "pick-up(zz)")
    assert not answer.ok and "unknown object zz" in answer.error and oracle.wmq == 0


def test_refusal_names_the_missing_preconditions():
    world = load_problem(shipped("blocksworld")).world
    state = world.initial_state()
    holding = next(op for op in world.operators if op.name == "put-down")
    with pytest.raises(InvalidAction, match=r"requires holding\("):
        world.step(state, holding.text)


def test_typed_logistics_respects_subtypes():
    world = load_problem(shipped("logistics")).world
    fly = [op for op in world.operators if op.name == "fly-airplane"]
    airports = {o for o, t in world.problem.objects.items() if t == "airport"}
    assert fly and all(op.args[1] in airports and op.args[2] in airports for op in fly)


def test_paper_grippers_domain_with_object_type_loads(tmp_path):
    root = need_shared(SHARED / "paper_datasets" / "grippers")
    loaded = load_problem(root / "problems" / "grippers_2.pddl", root / "gripper-strips.pddl")
    state = loaded.world.initial_state()
    action = loaded.world.valid_actions(state)[0]
    assert loaded.world.step(state, action) != state


def test_planbench_optimal_length_is_read_from_its_plans_file(planbench):
    problem = planbench / "blocksworld" / "generated_basic" / "instance-2.pddl"
    assert known_optimal_length(problem) == 4


@pytest.mark.parametrize(
    "text, message",
    [
        ("(define (domain d) (:requirements :strips) (:predicates (p ?x))", "never closed"),
        ("(define (domain d) (:requirements :fluents) (:predicates (p)) (:action a :parameters () :effect (p)))", "not supported"),
        ("(define (domain d) (:predicates (p ?x)) (:action a :parameters (?x) :precondition (q ?x) :effect (p ?x)))", "undeclared predicate q"),
        ("(define (domain d) (:predicates (p ?x)) (:action a :parameters (?x) :precondition (p ?y) :effect (p ?x)))", "not one of its parameters"),
        ("(define (domain d) (:predicates (p ?x)) (:action a :parameters (?x) :precondition (or (p ?x)) :effect (p ?x)))", "'or'"),
        ("(define (domain d) (:predicates (p ?x)))", "no actions"),
        ("(define (problem p) (:domain d))", "this is a problem file"),
        ("just words", "outside any parenthesis"),
        ("(define (domain d) (:predicates (p ?x)) (:action a :parameters (?x) :effect (p ?x))) (extra)", "after the end"),
    ],
)
def test_malformed_domains_give_one_clear_message(text, message):
    with pytest.raises(PDDLError, match=message):
        parse_domain(text, "d.pddl")


@pytest.mark.parametrize(
    "text, message",
    [
        ("(define (problem p) (:domain other) (:objects a) (:init) (:goal (ontable a)))", "for domain 'other'"),
        ("(define (problem p) (:domain blocksworld) (:objects a) (:init (ontop a)) (:goal (ontable a)))", "undeclared predicate ontop"),
        ("(define (problem p) (:domain blocksworld) (:objects a) (:init (on a)) (:goal (ontable a)))", "takes 2"),
        ("(define (problem p) (:domain blocksworld) (:objects a) (:init (ontable b)) (:goal (ontable a)))", "unknown object b"),
        ("(define (problem p) (:domain blocksworld) (:objects a) (:init (ontable a)))", "no :goal"),
        ("(define (problem p) (:domain blocksworld) (:objects a) (:init (ontable a)) (:goal (and (ontable a))", "never closed"),
    ],
)
def test_malformed_problems_give_one_clear_message(text, message):
    domain = load_domain(BW / "domain.pddl")
    with pytest.raises(PDDLError, match=message):
        parse_problem(text, domain, "p.pddl")


def test_world_from_files_reports_missing_files(tmp_path):
    with pytest.raises(InputFileError, match="domain file not found"):
        PDDLWorld.from_files(tmp_path / "nope.pddl", tmp_path / "p.pddl")


def _many_blocks(tmp_path, count: int):
    """A Blocksworld problem with ``count`` blocks: about 2·count² ground actions."""
    names = [f"b{i}" for i in range(count)]
    init = " ".join(f"(ontable {n}) (clear {n})" for n in names)
    path = tmp_path / f"blocks{count}.pddl"
    path.write_text(f"(define (problem many) (:domain blocksworld) (:objects {' '.join(names)})\n"
                    f"(:init (handempty) {init})\n(:goal (and (on b0 b1))))\n")
    return path


def test_grounding_a_huge_problem_stops_at_the_deadline_in_one_line(tmp_path):
    from typer.testing import CliRunner

    from qplan.cli.main import app

    big = _many_blocks(tmp_path, 700)
    result = CliRunner().invoke(app, ["solve", str(big), "--domain", str(DOMAINS / "blocksworld" / "domain.pddl"), "--planner", "bfs",
                                      "--budget", "5", "--deadline", "0.3"])
    assert result.exit_code == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and f"grounding {big} stopped at the --deadline of 0.3 s" in lines[0], result.stderr


def test_grounding_stops_at_the_memory_limit(tmp_path):
    from qplan.domains.bounds import LoadLimitError, LoadLimits, resident_mb

    big = _many_blocks(tmp_path, 700)
    with pytest.raises(LoadLimitError, match="stopped at the memory limit of .* MB .*QPLAN_MEMORY_MB"):
        load_problem(big, DOMAINS / "blocksworld" / "domain.pddl", world="pddlgym", limits=LoadLimits(memory_mb=int(resident_mb()) + 30))
