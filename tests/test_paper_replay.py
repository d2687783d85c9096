"""Every shared recorded run of the paper (ReAct, ToI-DFS, ToI-BFS, Boomerang) replayed through
qplan with ``profile=paper``: the recorded outcomes must come back."""

import json

import pytest
from typer.testing import CliRunner

from qplan.bench.replay.paper_runs import replay_transcripts
from qplan.bench.run import RunOptions, run_planner
from qplan.cli.main import app
from qplan.core.records import LLMCallEvent
from qplan.core.transcripts import read_rows as read_transcripts
from qplan.core.transcripts import recorded_order
from qplan.domains.load import load_problem
from tests.conftest import SHARED, need_shared

RUNS = SHARED / "paper_runs"
BASE = SHARED / "planbench" / "blocksworld"
COUNTS = {"react": 27, "toi_dfs": 20, "toi_bfs": 12}
PAPER = {"profile": "paper"}


def transcripts(stem: str):
    need_shared(BASE)
    return need_shared(RUNS / f"{stem}_blocksworld_transcripts.jsonl")


@pytest.mark.slow
@pytest.mark.parametrize("stem", list(COUNTS))
def test_paper_profile_with_recorded_orders_reproduces_every_recorded_run(stem):
    replayed = replay_transcripts(transcripts(stem), BASE, options=PAPER, action_order="recorded")
    assert len(replayed) == COUNTS[stem]
    assert sum(r.matches for r in replayed) / len(replayed) >= 0.98
    # Beyond goal and WMQ: nodes, the plan of every success, and every recorded response used.
    assert [r.problem for r in replayed if not r.exact] == []
    assert all(r.order_misses == 0 for r in replayed)  # every order needed was in the recording


@pytest.mark.slow
def test_boomerang_paper_profile_reproduces_all_250():
    replayed = replay_transcripts(transcripts("boomerang"), BASE, options=PAPER)
    assert sum(r.exact for r in replayed) == 250 and sum(r.goal for r in replayed) == 243


# Sorted order changes which child a recorded rating lands on (docs/faithfulness.md explains each).
SORTED_MISMATCHES = {"react": [], "toi_dfs": ["generated_basic/instance-21.pddl", "generated_basic/instance-252.pddl"],
                     "toi_bfs": ["generated_basic_3/instance-100.pddl"]}
DEFAULT_MATCHES = {"react": 27, "toi_dfs": 11, "toi_bfs": 1}


@pytest.mark.slow
@pytest.mark.parametrize("stem", list(COUNTS))
def test_sorted_order_and_default_profile_figures(stem):
    replayed = replay_transcripts(transcripts(stem), BASE, options=PAPER, action_order="sorted")
    assert [r.problem for r in replayed if not r.matches] == SORTED_MISMATCHES[stem]
    default = replay_transcripts(transcripts(stem), BASE, options={}, action_order="sorted")
    assert sum(r.matches for r in default) == DEFAULT_MATCHES[stem]


@pytest.mark.slow
@pytest.mark.parametrize("stem", list(COUNTS))
def test_render_llm_replay_serves_each_translation_to_the_translation_call(stem):
    path = transcripts(stem)
    for row in read_transcripts(path):
        problem = load_problem(BASE / row["problem"])
        result, trace = run_planner(problem, {"react": "react", "toi_dfs": "toi-dfs", "toi_bfs": "toi-bfs"}[stem],
                                    RunOptions(budget=None, model=f"replay/{path}", cache="off",
                                               planner_options={**PAPER, "render": "llm"},
                                               action_order=recorded_order(path, problem.key)))
        got = [e for e in trace.events if isinstance(e, LLMCallEvent)]
        translations = [e.text for e in got if e.purpose.startswith("render_")]
        assert translations == [t["response"] for t in row["translations_inferred"]]
        assert [e.text for e in got] == row["responses_with_translations"]
        assert result.wmq == row["total_edges_expanded"] and (result.status == "solved") == row["reached_goal"]


def test_recorded_orders_are_the_skip_entries_and_prompt_listings_of_the_run():
    path = transcripts("toi_bfs")
    row = next(r for r in read_transcripts(path) if r["problem"] == "generated_basic_3/instance-100.pddl")
    order = recorded_order(path, row["problem"])
    assert order.arrange(["put-down(b)", "stack(b,c)"]) == ["stack(b,c)", "put-down(b)"]
    skips = [c["actions"] for c in row["calls"] if c["skip"]]
    assert ["stack(b:default,c:default)", "put-down(b:default)"] in skips


@pytest.mark.slow
def test_qplan_replay_of_a_transcripts_file_compares_with_the_recording():
    path = transcripts("toi_bfs")
    runner = CliRunner()
    done = runner.invoke(app, ["replay", str(path), "-o", "profile=paper", "--json"])
    assert done.exit_code == 0, done.output
    report = json.loads(done.stdout)
    assert report["matches"] == report["exact"] == 12 and report["action_order"] == "recorded"
    done = runner.invoke(app, ["replay", str(path), "-o", "profile=paper", "--action-order", "sorted"])
    assert done.exit_code == 1
    assert "generated_basic_3/instance-100.pddl: recorded goal=True" in done.stdout
    assert "1 of 12 recorded outcomes not reproduced" in done.output
    done = runner.invoke(app, ["replay", str(path), "-o", "profile=nope"])
    assert done.exit_code == 2 and "unknown profile 'nope'" in done.output
