"""PlanBench's rules as qplan rebuilt them: wording, prompt layout, plan extraction, feedback.

Every input here is made up for the test; the replays of PlanBench's own files are in
tests/test_planbench_replay.py.
"""

from __future__ import annotations

import pytest

from qplan.planners.planbench import prompts
from qplan.planners.planbench.extract import (
    ExtractionError,
    as_recorded,
    blocksworld_plan,
    logistics_plan,
    pddl_plan,
    text_action,
)
from qplan.planners.planbench.feedback import (
    goal_message,
    precondition_message,
    unmet_preconditions,
)
from qplan.planners.planbench.pddl_text import ProblemFacts
from qplan.planners.planbench.vocab import BLOCKSWORLD, LOGISTICS

BW_ACTIONS = {"pick-up": 1, "put-down": 1, "stack": 2, "unstack": 2}
LOG_ACTIONS = {"load-truck": 3, "load-airplane": 3, "unload-truck": 3, "unload-airplane": 3,
               "drive-truck": 4, "fly-airplane": 3}


def test_object_names_follow_planbench_encoding():
    assert BLOCKSWORLD.object_name("c") == "orange block"
    assert LOGISTICS.object_name("l2-1") == "location_2_1"
    assert LOGISTICS.object_name("t0") == "truck_0"
    # one slot, two digits: PlanBench's template keeps the first digit only
    assert LOGISTICS.object_name("p12") == "package_1"


def test_facts_are_sorted_by_name_then_arguments_and_joined_with_a_final_and():
    atoms = [("ontable", "b"), ("clear", "b"), ("on", "a", "b"), ("handempty",), ("clear", "a")]
    assert prompts.describe(atoms, BLOCKSWORLD) == (
        "the red block is clear, the blue block is clear, the hand is empty, "
        "the red block is on top of the blue block and the blue block is on the table")
    assert prompts.describe([("on", "d", "a")], BLOCKSWORLD) == "the yellow block is on top of the red block"


def test_type_facts_are_dropped_from_a_logistics_description():
    atoms = [("truck", "t0"), ("at", "t0", "l0-0"), ("airport", "l0-0"), ("city", "c0")]
    assert prompts.describe(atoms, LOGISTICS) == "location_0_0 is an airport and truck_0 is at location_0_0"


def test_statement_layouts_one_shot_example_query_and_zero_shot_question():
    facts = ProblemFacts(objects=["a", "b"], init=[("ontable", "a"), ("on", "b", "a"), ("clear", "b"),
                                                  ("handempty",)], goal=[("on", "a", "b")])
    example = prompts.statement(facts, BLOCKSWORLD, prompts.plan_lines([("unstack", ("b", "a"))], BLOCKSWORLD))
    assert example.startswith("\n[STATEMENT]\nAs initial conditions I have that, the blue block is clear, the hand")
    assert example.endswith("My goal is to have that the red block is on top of the blue block.\n\n"
                            "My plan is as follows:\n\n[PLAN]\nunstack the blue block from on top of the red "
                            "block\n[PLAN END]\n")
    assert prompts.statement(facts, BLOCKSWORLD).endswith("My plan is as follows:\n\n[PLAN]")
    assert prompts.statement(facts, BLOCKSWORLD, ask=True).endswith(
        "\n\nWhat is the plan to achieve my goal? Just give the actions in the plan.")
    # one-shot: intro, example, query, and (recorded runs) a final newline
    text = prompts.nl_prompt("INTRO\n", facts, BLOCKSWORLD, (facts, [("unstack", ("b", "a"))]), True)
    assert text.startswith("INTRO\n\n[STATEMENT]") and text.count("[STATEMENT]") == 2 and text.endswith("[PLAN]\n")


def test_introduction_variants_differ_only_where_planbench_changed_them():
    base = prompts.intro("blocksworld", "base")
    clear = prompts.intro("blocksworld", "clear_rule")
    spaced = prompts.intro("blocksworld", "clear_rule_space")
    assert clear == base + prompts.CLEAR_RULE and spaced == clear[:-1] + " \n"
    assert base.startswith("I am playing with a set of blocks") and base.endswith("my hand becomes empty.\n")
    examples = prompts.intro("logistics", "examples")
    assert "For example, load package_1" in examples and "For example" not in prompts.intro("logistics", "base")
    with pytest.raises(Exception, match="no 'examples' introduction for blocksworld"):
        prompts.intro("blocksworld", "examples")


def test_pddl_prompt_strips_each_file_and_shows_the_example_plan():
    text = prompts.pddl_prompt("\n(define (domain d))\n\n", "\n\n(define (problem q))\n", ("(define (problem e))\n",
                               ["(pick-up a)", "(stack a b)"]), final_newline=True)
    assert "[DOMAIN]\n(define (domain d))\n\n[PROBLEM]\n(define (problem e))\n\n" in text
    assert "[PLAN]\n(pick-up a)\n(stack a b)\n[PLAN_END]\n\n[QUERY PROBLEM]\n(define (problem q))\n\n\n" in text
    zero = prompts.pddl_prompt("(define (domain d))", "(define (problem q))", None, final_newline=False)
    assert zero.startswith("Here is a pddl domain, a planning problem.") and "[PROBLEM]" not in zero
    assert zero.endswith("[QUERY PROBLEM]\n(define (problem q))\n\n")


def test_blocksworld_extraction_reads_only_the_plan_section():
    reply = ("Some thoughts about the red block.\n[PLAN]\n1. **Unstack** the blue block from on top of the red block\n"
             "Put down the blue block\nthen pick up the red block and the red block again\n"
             "stack the red block on top of the gold block\n[PLAN END]\nstack the red block on top of the blue block")
    plan, readable = blocksworld_plan(reply, BW_ACTIONS, BLOCKSWORLD)
    assert plan == ["(unstack b a)", "(put-down b)", "(pick-up a)", "(stack a l)"]
    assert readable[0] == "(unstack blue red)"


def test_blocksworld_extraction_skips_lines_with_the_wrong_number_of_blocks():
    plan, _ = blocksworld_plan("stack the red block\nunstack the red block from the blue block on the cyan block\n"
                               "pick up the cyan block", BW_ACTIONS, BLOCKSWORLD)
    assert plan == ["(pick-up h)"]


def test_blocksworld_extraction_takes_the_first_action_in_domain_order():
    # both "stack" and "unstack" are words of the line: stack comes first in the domain
    plan, _ = blocksworld_plan("unstack or stack the red block onto the blue block", BW_ACTIONS, BLOCKSWORLD)
    assert plan == ["(stack a b)"]
    assert text_action("pick-up", BLOCKSWORLD) == "pick up" and text_action("stack", BLOCKSWORLD) == "stack"


def test_logistics_extraction_numbers_vehicles_and_cities():
    reply = ("1. Load package_0 into truck_1 at location_1_0.\n2. Drive truck_1 from location_1_0 to location_1_1\n"
             "12. Fly airplane_0 from location_1_0 to location_0_0.\nUnload package_0 from truck_1 at location_1_1"
             "\n[PLAN END]\nThat is all.")
    assert logistics_plan(reply, LOG_ACTIONS) == [
        "(load-truck p0 t1 l1-0)", "(drive-truck t1 l1-0 l1-1 c1)", "(fly-airplane a0 l1-0 l0-0)",
        "(unload-truck p0 t1 l1-1)"]


def test_logistics_remarks_are_read_as_planbench_read_them():
    # a word that opens the remark ends the action; digit words inside the remark are objects
    assert logistics_plan("load package_3 into truck_0 at location_0_2 (package_3 waits at location_0_2)",
                          LOG_ACTIONS) == ["(load-truck p3 t0 l0-2)"]
    assert logistics_plan("fly airplane_0 from location_0_0 to location_2_0 (from city_0 to city_2)",
                          LOG_ACTIONS) == ["(fly-airplane a0 l0-0 l2-0 c0 c2)"]
    # four objects: the drive gets no city of its own
    assert logistics_plan("drive truck_0 from location_0_1 to location_0_0 (now at location_0_0)",
                          LOG_ACTIONS) == ["(drive-truck t0 l0-1 l0-0 l0-0)"]
    assert as_recorded("(fly-airplane a0 l1-0 (1 c0))") == "(fly-airplane a0 l1-0)"
    assert as_recorded("(drive-truck t0 l0-1 l0-0 c0))") == "(drive-truck t0 l0-1 l0-0 c0)"


def test_logistics_lines_planbench_could_not_read_make_the_reply_unreadable():
    with pytest.raises(ExtractionError):
        logistics_plan("1\nload package_0 into truck_0 at location_0_0", LOG_ACTIONS)
    with pytest.raises(ExtractionError, match="no truck or airplane"):
        logistics_plan("load package_0 into location_0_1 at location_0_0", LOG_ACTIONS)
    with pytest.raises(ExtractionError, match="no vehicle"):
        logistics_plan("fly somewhere", LOG_ACTIONS)


def test_pddl_extraction_keeps_domain_actions_in_order_without_checking_arity():
    reply = ("Plan:\n1. (UNSTACK A C) ; first\n(pickle-up b)\n(:stack a b)\n(put-down  a)(stack c on b)\n"
             "The goal (on a b) holds.")
    assert pddl_plan(reply, BW_ACTIONS) == ["(unstack a c)", "(put-down a)", "(stack c on b)"]


def test_feedback_wording_and_spacing_follow_planbench():
    one = precondition_message(3, ("stack", ("a", "b")), [("clear", "b")], BLOCKSWORLD)
    assert one == ("The above plan is invalid.The following action at step 3 has an unmet precondition:\n"
                   "stack the red block on top of the blue block\nThe unmet precondition is:\nthe blue block is clear")
    two = precondition_message(1, ("unstack", ("a", "c")), [("on", "a", "c"), ("clear", "a")], BLOCKSWORLD)
    assert two.startswith("The above plan is invalid. The following action at step 1 has unmet preconditions:\n")
    assert two.endswith("The unmet preconditions are:\nthe red block is clear and the red block is on top of the "
                        "orange block")
    assert goal_message([("on", "a", "b")], BLOCKSWORLD) == (
        "The above plan is invalid. This is the unmet goal condition:\nthe red block is on top of the blue block")
    assert goal_message([("on", "c", "a"), ("on", "a", "b")], BLOCKSWORLD).startswith(
        "The above plan is invalid. These are the unmet goal conditions:\nthe red block is on top of the blue")


def test_unmet_preconditions_are_read_from_the_oracles_refusal():
    assert unmet_preconditions("unstack(a,c) is not applicable: it requires clear(a), on(a,c)") == [
        ("clear", "a"), ("on", "a", "c")]
    assert unmet_preconditions("pick-up(a) is not applicable: it requires handempty") == [("handempty",)]
    assert unmet_preconditions("stack(e,b) names unknown object e") is None


def test_planbench_current_code_layouts_of_pddl_prompts_and_the_logistics_introduction():
    problem = "\n\n(define (problem q)\n(:init)\n)\n\n"
    zero = prompts.pddl_prompt("(define (domain d))", problem, None, final_newline=False, layout="code")
    assert zero.startswith("The following is a PDDL specification of a planning problem.")
    # PlanBench's cut: the text after "(define" less its last character, stripped (its leading
    # space too), then "\n)"
    assert zero.endswith("[QUERY PROBLEM]\n(define(problem q)\n(:init)\n)\n)\n\n[PLAN]")
    one = prompts.pddl_prompt("(define (domain d))", problem, ("(define (problem e))", ["(pick-up a)"]),
                              final_newline=False, layout="code")
    assert "[PLAN]\n(pick-up a)\n; cost = 1 (unit cost)\n[PLAN_END]" in one
    config = prompts.intro("logistics", "config")
    assert "Load a package into a truck. \nLoad a package into an airplane.\n" in config
    base = prompts.intro("logistics", "base")
    assert len(config) == len(base) + len(prompts.SPACED_LINES)
    assert all(f"{line} \n" in config and f"{line}\n" in base for line in prompts.SPACED_LINES)


def test_feedback_lists_keep_empty_wordings_as_planbench_joins_them():
    from qplan.planners.planbench.feedback import fact_list

    # sorted as at_t0_l0-0, truck_t0; the type fact is worded as nothing but keeps its place
    assert fact_list([("truck", "t0"), ("at", "t0", "l0-0")], LOGISTICS) == "truck_0 is at location_0_0 and "
    assert fact_list([("on", "a", "b"), ("unknown", "x")], BLOCKSWORLD) == "the red block is on top of the blue block"


def test_state_tracking_example_shows_each_state_action_and_reason(tmp_path):
    from qplan.planners.planbench.pddl_text import domain_schemas
    from tests.conftest import DOMAINS

    schemas = domain_schemas(DOMAINS / "blocksworld" / "domain.pddl")
    init = [("on", "b", "a"), ("ontable", "a"), ("clear", "b"), ("handempty",)]
    text = prompts.tracked_plan(init, [("unstack", ("b", "a"))], schemas, BLOCKSWORLD)
    assert text == (
        "\n1. Current State: the blue block is clear, the hand is empty, the blue block is on top of the red block "
        "and the red block is on the table\n"
        "   Action: unstack the blue block from on top of the red block\n"
        "   Reason: The above action is applicable in the current state because its preconditions; the blue block "
        "is clear, the hand is empty and the blue block is on top of the red block, are satisfied in the current "
        "state.\n"
        "   Resulting State: the red block is clear, the hand is currently holding blue block and the red block is "
        "on the table\n"
        "\nFinal State: the red block is clear, the hand is currently holding blue block and the red block is on "
        "the table\n"
        "The goal conditions are satisfied in the final state. Hence, the above plan is valid.\n[PLAN END]\n")
    facts = ProblemFacts(objects=["a", "b"], init=init, goal=[("holding", "b")])
    statement = prompts.tracked_statement(facts, BLOCKSWORLD, None)
    assert statement.endswith("the red block is on the table\nMy goal is to have that the hand is currently holding "
                              "blue block.\nMy plan is as follows:\n\n[PLAN]")
    assert prompts.intro("blocksworld", "state_tracking").endswith("where all the goals are satisfied.\n")


def test_state_tracking_replies_are_read_from_their_action_lines():
    from qplan.planners.planbench.extract import tracked_actions

    reply = ("1. Current State: the red block is clear\n   Action: pick up the red block\n   Reason: ...\n"
             "2. Current State: ...\n   Action: stack the red block on top of the blue block\n[PLAN END]")
    assert tracked_actions(reply) == "pick up the red block\nstack the red block on top of the blue block"
    assert blocksworld_plan(tracked_actions(reply), BW_ACTIONS, BLOCKSWORLD)[0] == ["(pick-up a)", "(stack a b)"]
