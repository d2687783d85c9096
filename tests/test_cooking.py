"""The cooking simulator: actions, timers, cuts, placeholder goals, task families, variants."""

import json

import pytest

from qplan.core.errors import ActionSyntaxError, InvalidAction
from qplan.core.oracle import BudgetedOracle
from qplan.core.plans import check_plan
from qplan.domains.cooking.search import optimal_plan
from qplan.domains.cooking.tasks import (
    FAMILIES,
    FAMILY_DIR,
    SHORTEST,
    load_task,
    task_from_dict,
    variant,
)
from qplan.domains.cooking.world import CookingWorld

R = "robot1"


def world(stations, items, at, goal, cooked=()):
    return CookingWorld(task_from_dict({"stations": stations, "items": items, "robot_at": at, "goal": goal,
                                        "cooked": list(cooked), "goal_text": "g", "text": "t"}, "test"))


def run(w, actions):
    state = w.initial_state()
    for action in actions:
        state = w.step(state, w.parse_action(action))
    return state


KITCHEN = dict(stations=["table1", "table2", "stove1", "board1"],
               items={"table1": ["patty1"], "table2": ["lettuce1"]}, at="table1",
               goal=[["cooked", "patty#1"], ["cut", "lettuce#1"]])


def test_move_needs_a_vacant_other_station():
    w = world(**KITCHEN)
    s = w.initial_state()
    assert f"Move {R} from table1 to stove1" in w.valid_actions(s)
    assert f"Move {R} from table1 to table1" not in w.valid_actions(s)
    assert w.step(s, f"Move {R} from table1 to stove1").at == "stove1"


def test_pick_and_place():
    w = world(**KITCHEN)
    s = run(w, [f"Pick up patty1 from table1 using {R}"])
    assert s.holding == "patty1" and s.stack("table1") == ()
    with pytest.raises(InvalidAction):
        w.step(s, f"Pick up lettuce1 from table2 using {R}")  # hand full, and not at table2
    s = run(w, [f"Pick up patty1 from table1 using {R}", f"Move {R} from table1 to stove1",
                f"Place patty1 on stove1 using {R}"])
    assert s.holding is None and s.stack("stove1") == ("patty1",)
    assert f"Place lettuce1 on stove1 using {R}" not in w.valid_actions(s)


def test_pick_needs_the_item_alone_and_place_needs_an_empty_station():
    w = world(["table1", "table2"], {"table1": ["bottombun1", "patty1"], "table2": ["cheese1"]}, "table1",
              [["atop", "cheese#1", "patty#1"]])
    s = w.initial_state()
    assert not any(a.startswith("Pick up") for a in w.valid_actions(s))
    assert f"Unstack patty1 from bottombun1 using {R}" in w.valid_actions(s)
    s = run(w, [f"Unstack patty1 from bottombun1 using {R}", f"Move {R} from table1 to table2"])
    assert not any(a.startswith("Place") for a in w.valid_actions(s))  # table2 is taken
    assert f"Stack patty1 on top of cheese1 using {R}" in w.valid_actions(s)


def test_stack_and_unstack():
    w = world(["table1", "table2"], {"table1": ["bottombun1"], "table2": ["topbun1"]}, "table2",
              [["atop", "topbun#1", "bottombun#1"]])
    s = run(w, [f"Pick up topbun1 from table2 using {R}", f"Move {R} from table2 to table1",
                f"Stack topbun1 on top of bottombun1 using {R}"])
    assert s.stack("table1") == ("bottombun1", "topbun1") and not s.clear("bottombun1") and s.clear("topbun1")
    assert w.is_goal(s)
    s = w.step(s, f"Unstack topbun1 from bottombun1 using {R}")
    assert s.holding == "topbun1" and s.clear("bottombun1") and not w.is_goal(s)


def test_cooking_is_done_at_the_end_of_the_third_step_after_cook():
    w = world(["stove1"], {"stove1": ["patty1"]}, "stove1", [["cooked", "patty#1"]])
    s = w.step(w.initial_state(), f"Cook patty1 on stove1 using {R}")
    assert s.cooking("patty1") and f"Cook patty1 on stove1 using {R}" not in w.valid_actions(s)
    s = w.step(s, "Do nothing")
    s = w.step(s, "Do nothing")
    assert s.cooking("patty1") and not w.is_goal(s)
    s = w.step(s, "Do nothing")
    assert s.cooked("patty1") and w.is_goal(s)
    assert f"Cook patty1 on stove1 using {R}" in w.valid_actions(s)  # still offered, does nothing
    assert w.step(s, f"Cook patty1 on stove1 using {R}").cooked("patty1")


def test_taking_the_patty_off_pauses_and_putting_it_back_resumes():
    w = world(["stove1", "table1"], {"stove1": ["patty1"]}, "stove1", [["cooked", "patty#1"]])
    s = run(w, [f"Cook patty1 on stove1 using {R}", "Do nothing", f"Pick up patty1 from stove1 using {R}"])
    assert s.timer("patty1") == ("stove1", 2)
    s = run(w, [f"Cook patty1 on stove1 using {R}", "Do nothing", f"Pick up patty1 from stove1 using {R}",
                "Do nothing", "Do nothing"])
    assert s.timer("patty1") == ("stove1", 2)  # paused while held
    s = w.step(s, f"Place patty1 on stove1 using {R}")  # back on: resumes without a new cook
    assert s.timer("patty1") == ("stove1", 3)
    s = w.step(s, "Do nothing")
    assert s.cooked("patty1")


def test_stacking_on_a_cooking_patty_does_not_stop_it():
    w = world(["stove1", "table1"], {"stove1": ["patty1"], "table1": ["cheese1"]}, "stove1", [["cooked", "patty#1"]])
    s = run(w, [f"Cook patty1 on stove1 using {R}", f"Move {R} from stove1 to table1",
                f"Pick up cheese1 from table1 using {R}", f"Move {R} from table1 to stove1",
                f"Stack cheese1 on top of patty1 using {R}"])
    assert s.stack("stove1") == ("patty1", "cheese1") and s.cooked("patty1")


def test_three_cuts():
    w = world(["board1"], {"board1": ["lettuce1"]}, "board1", [["cut", "lettuce#1"]])
    cut = f"Cut lettuce1 on board1 using {R}"
    s = run(w, [cut, cut])
    assert s.cut_count("lettuce1") == 2 and not w.is_goal(s)
    s = w.step(s, cut)
    assert s.is_cut("lettuce1") and w.is_goal(s)
    assert cut in w.valid_actions(s)  # still offered after it is done


def test_cook_and_cut_need_the_right_station_and_item():
    w = world(["board1", "stove1"], {"board1": ["patty1"], "stove1": ["lettuce1"]}, "board1", [["cut", "lettuce#1"]])
    assert not any(a.startswith(("Cut", "Cook")) for a in w.valid_actions(w.initial_state()))


def test_placeholder_goals_need_distinct_objects():
    w = world(["stove1", "stove2"], {"stove1": ["patty1"], "stove2": ["patty2"]}, "stove1",
              [["cooked", "patty#1"], ["cooked", "patty#2"]])
    s = run(w, [f"Cook patty1 on stove1 using {R}", "Do nothing", "Do nothing", "Do nothing"])
    assert s.cooked("patty1") and not w.is_goal(s)  # one patty cannot stand for both
    assert w.unmet_goals(s) == ["cooked(patty#2)"]
    s = run(w, [f"Cook patty1 on stove1 using {R}", f"Move {R} from stove1 to stove2",
                f"Cook patty2 on stove2 using {R}", "Do nothing", "Do nothing", "Do nothing"])
    assert w.is_goal(s)


def test_any_binding_of_the_placeholders_will_do():
    w = world(["table1", "table2"], {"table1": ["patty2"], "table2": ["patty1"]}, "table1",
              [["on", "patty#1", "table#1"]], cooked=[])
    assert w.is_goal(w.initial_state())


def test_action_strings_are_exact_but_case_and_space_tolerant():
    w = world(**KITCHEN)
    assert w.parse_action("  pick UP patty1   from table1 using robot1. ") == "Pick up patty1 from table1 using robot1"
    assert w.parse_action("do NOTHING") == "Do nothing"
    with pytest.raises(ActionSyntaxError):
        w.parse_action("grab patty1")
    oracle = BudgetedOracle(w)
    assert not oracle.query(w.initial_state(), "Pick up patty9 from table1 using robot1").ok
    text = "Action Sequence: Pick up patty1 from table1 using robot1, move robot1 from table1 to stove1, Do nothing"
    assert w.find_actions(text) == ["Pick up patty1 from table1 using robot1", "Move robot1 from table1 to stove1",
                                    "Do nothing"]


def test_text_describes_every_object_in_sentences():
    w, _ = load_task(FAMILY_DIR / "cook_then_cut.json")
    text = w.describe_state(w.initial_state())
    assert "stove1 is a stove." in text and "patty1 is directly on top of table1." in text
    assert "robot1 is holding nothing." in text and "robot1 is at table1." in text
    assert w.describe_goal() and "Cook" in w.describe_domain()
    assert w.valid_actions(w.initial_state())[-1] in ("Pick up patty1 from table1 using robot1",)


@pytest.mark.slow
@pytest.mark.parametrize("family", [f for f in FAMILIES if f != "cheese_burger"])
def test_family_shortest_lengths_and_pruned_search_is_exact(family):
    w, data = load_task(FAMILY_DIR / f"{family}.json")
    pruned = optimal_plan(w)
    assert len(pruned) == SHORTEST[family] == data["optimal_length"]
    assert len(optimal_plan(w, prune=False)) == SHORTEST[family]


@pytest.mark.slow
def test_cheese_burger_is_18():
    w, _ = load_task(FAMILY_DIR / "cheese_burger.json")
    plan = optimal_plan(w)
    assert len(plan) == 18
    ok = check_plan(w, plan).valid
    assert ok


def test_variants_are_seeded_and_add_distractors():
    a, b, c = variant("cook_patties", 4), variant("cook_patties", 4), variant("cook_patties", 5)
    assert a == b and a != c
    base = json.loads((FAMILY_DIR / "cook_patties.json").read_text())
    assert len(a["stations"]) > len(base["stations"])
    assert sum(len(v) for v in a["items"].values()) > sum(len(v) for v in base["items"].values())


SHIPPED = FAMILY_DIR / "problems"


def test_shipped_variants_are_solvable_within_their_recorded_optimum():
    files = sorted(p for p in SHIPPED.glob("*.json") if p.name != "meta.json")
    assert len(files) == 100
    families = set()
    for path in files:
        w, data = load_task(path)
        families.add(data["family"])
        verdict = check_plan(w, data["optimal_plan"])
        assert verdict.valid and verdict.executed == data["optimal_length"], path
    assert families == set(FAMILIES)


def test_shipped_variants_regenerate_identically(tmp_path):
    from qplan.domains.cooking.tasks import generate_cooking

    generate_cooking(7, 1, tmp_path)  # the seven fast families of seed 1
    for path in sorted(tmp_path.glob("*-s1.json")):
        assert json.loads(path.read_text()) == json.loads((SHIPPED / path.name).read_text())


def test_cli_solve_and_bench_cooking(tmp_path):
    from typer.testing import CliRunner

    from qplan.bench.results import iter_results
    from qplan.cli.main import app

    runner = CliRunner()
    out = runner.invoke(app, ["solve", "domains/cooking/base_cook", "--planner", "bfs", "--json"])
    assert out.exit_code == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["domain"] == "cooking" and data["success"] and data["plan_length"] == data["optimal_length"] == 4
    refused = runner.invoke(app, ["solve", "domains/cooking/base_cook.json", "--planner", "classical:astar-blind"])
    assert refused.exit_code == 2 and "reads only PDDL" in refused.stderr and "bfs" in refused.stderr
    bench = runner.invoke(app, ["bench", "domains/cooking", "--planner", "bfs", "--out", str(tmp_path / "run"),
                                "--jobs", "2"])
    assert bench.exit_code == 0, bench.stderr
    rows = list(iter_results(tmp_path / "run" / "results.jsonl"))
    assert len(rows) == 110 and all(r.domain == "cooking" for r in rows)
    assert {r.problem for r in rows if r.success} >= {"cooking/base_cook.json", "cooking/base_cut.json"}
    refused = runner.invoke(app, ["bench", "domains/cooking", "--planner", "classical", "--out", str(tmp_path / "x")])
    assert refused.exit_code == 2 and "reads only PDDL" in refused.stderr


def test_boomerang_on_cooking_with_the_scripted_model(tmp_path):
    from qplan.bench.run import RunOptions, run_planner
    from qplan.domains.load import load_problem
    from qplan.llm.fake import scripted

    scripted("cook").enqueue(
        "Think: wait.\nAction Sequence: Cook patty1 on stove1 using robot1, do nothing",
        "Reflect: cooking takes longer.\nAction Sequence: Cook patty1 on stove1 using robot1, Do nothing, "
        "Do nothing, Do nothing")
    result, trace = run_planner(load_problem("domains/cooking/base_cook.json"), "boomerang",
                                RunOptions(model="fake/cook", cache="off"))
    assert result.success and result.plan_length == 4 and result.llm_calls == 2
    feedback = scripted("cook").history[1].messages[-1]["content"]
    assert "Goal facts still unmet: cooked(patty#1)" in feedback and "patty1 is cooking." in feedback
    assert result.wmq == 4  # cook and the first wait were known from the first attempt
