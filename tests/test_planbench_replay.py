"""qplan replay on PlanBench's recorded results files (../shared/planbench_runs): the prompts,
extracted plans, verdicts and back-prompting conversations reproduced; bad input refused."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from qplan.bench.replay.planbench import infer, replay_results
from qplan.cli.main import app
from qplan.llm.planbench_runs import read_results
from tests.conftest import SHARED, need_shared

RUNS = SHARED / "planbench_runs"
FILES = {
    "blocksworld/gpt-4_chat/task_1_plan_generation.json": ("planbench", "one_shot", "nl"),
    "blocksworld/gpt-4_chat/task_1_plan_generation_zero_shot.json": ("planbench", "zero_shot", "nl"),
    "blocksworld/gpt-4_chat/task_1_plan_generation_pddl.json": ("planbench", "one_shot", "pddl"),
    "blocksworld/gpt-4_chat/task_1_plan_generation_zero_shot_pddl.json": ("planbench", "zero_shot", "pddl"),
    "blocksworld/gpt-4_chat/task_1_plan_generation_backprompting.json": ("backprompt", "one_shot", None),
    "logistics/gpt-4_chat/task_1_plan_generation.json": ("planbench", "one_shot", "nl"),
    "logistics/gpt-4_chat/task_1_zero_shot_plan_generation.json": ("planbench", "zero_shot", "nl"),
}


@pytest.mark.parametrize("name", sorted(FILES))
def test_settings_are_inferred_from_the_file(name):
    path = need_shared(RUNS / name)
    settings = infer(path, read_results(path))
    planner, prompt, form = FILES[name]
    assert settings.planner == planner and settings.options["prompt"] == prompt
    assert settings.options.get("form") == form


@pytest.mark.parametrize("name", sorted(FILES))
def test_the_first_problems_of_every_file_are_reproduced(name):
    path = need_shared(RUNS / name)
    replay = replay_results(path, limit=4)
    assert len(replay.rows) == 4
    assert [r.differences() for r in replay.rows if not r.reproduced] == []


def test_the_one_shot_row_whose_recorded_prompt_holds_a_reply_is_reported():
    path = need_shared(RUNS / "blocksworld/gpt-4_chat/task_1_plan_generation.json")
    (row,) = replay_results(path, instances=[12]).rows
    # PlanBench's file has the reply pasted into this row's query and an empty llm_raw_response
    assert not row.prompt_same and not row.plan_same and row.verdict_same and not row.reproduced
    assert row.first_prompt_difference > 2000


def small_file(tmp_path, name, rows=3, change=None):
    data = json.loads((need_shared(RUNS / name)).read_text())
    data["instances"] = data["instances"][:rows]
    if change:
        change(data)
    out = tmp_path / "task_1_plan_generation_backprompting.json" if "backprompting" in name else tmp_path / "run.json"
    out.write_text(json.dumps(data))
    return out


def invoke(*args):
    return CliRunner().invoke(app, ["replay", *map(str, args)])


def test_cli_json_summary_is_the_last_line(tmp_path):
    path = small_file(tmp_path, "blocksworld/gpt-4_chat/task_1_plan_generation_backprompting.json")
    result = invoke(path, "--problems", SHARED / "planbench/blocksworld/generated_basic", "--json")
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout.strip().splitlines()[-1])
    assert summary["total"] == 3 and summary["reproduced"] == 3 and summary["feedback_same"] == 3


def test_cli_a_changed_recording_is_a_difference_with_exit_1(tmp_path):
    def flip(data):
        data["instances"][0]["correct"] = not data["instances"][0]["correct"]

    path = small_file(tmp_path, "blocksworld/gpt-4_chat/task_1_plan_generation_zero_shot.json", change=flip)
    result = invoke(path, "--problems", SHARED / "planbench/blocksworld/generated_basic")
    assert result.exit_code == 1
    assert "instance 1: correct recorded" in result.stdout and "reproduced 2/3" in result.stdout


@pytest.mark.parametrize("change, message", [
    (lambda d: d["instances"][0].pop("instance_id"), "not a PlanBench results file"),
    (lambda d: d["instances"][1].update(instance_id=99999), "instance 99999 has no problem file"),
    (lambda d: d["instances"][2].update(llm_raw_response=None), "its reply (llm_raw_response) is not text"),
    (lambda d: d["instances"][0].update(instance_id="x"), "instance_id 'x' is not a number"),
])
def test_cli_bad_input_is_one_line_and_exit_2(tmp_path, change, message):
    path = small_file(tmp_path, "blocksworld/gpt-4_chat/task_1_plan_generation_zero_shot.json", change=change)
    before = sorted(p.name for p in tmp_path.iterdir())
    result = invoke(path, "--problems", SHARED / "planbench/blocksworld/generated_basic")
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and result.stdout == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing written


def test_cli_missing_problem_folder_and_unreadable_file_exit_2(tmp_path):
    path = small_file(tmp_path, "blocksworld/gpt-4_chat/task_1_plan_generation_zero_shot.json")
    result = invoke(path, "--problems", tmp_path / "nowhere")
    assert result.exit_code == 2 and "problem folder not found" in result.stderr
    broken = tmp_path / "broken.json"
    broken.write_text('{"instances": [ oops')
    result = invoke(broken)
    assert result.exit_code == 2 and len(result.stderr.strip().splitlines()) == 1


# -- whole files: the figures docs/planbench.md reports ---------------------------------------

@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(FILES))
def test_whole_files_reproduce(name):
    path = need_shared(RUNS / name)
    summary = replay_results(path).summary()
    total = summary["total"]
    assert summary["prompt_same"] >= 0.99 * total, summary["differing"]
    assert summary["verdict_same"] == total, summary["differing"]
    if FILES[name][0] == "backprompt":
        assert summary["feedback_and_rounds_same"] >= 48
    assert summary["plan_and_verdict_same"] >= 0.99 * total, summary["differing"]


def test_qplan_bench_sweeps_with_the_recorded_model(tmp_path):
    name = "blocksworld/gpt-4_chat/task_1_plan_generation.json"
    results = need_shared(RUNS / name)
    folder = tmp_path / "generated_basic"
    folder.mkdir()
    source = SHARED / "planbench" / "blocksworld"
    for n in (1, 2, 3, 4):
        (folder / f"instance-{n}.pddl").write_text((source / "generated_basic" / f"instance-{n}.pddl").read_text())
    (tmp_path / "domain.pddl").write_text((source / "domain.pddl").read_text())
    out = tmp_path / "run"
    result = CliRunner().invoke(app, ["bench", *(str(folder / f"instance-{n}.pddl") for n in (2, 3, 4)),
                                      "-p", "planbench", "-m", f"planbench/{results}", "--out", str(out),
                                      "--cache", "off", "-b", "100"])
    assert result.exit_code == 0, result.output
    rows = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    recorded = {r["instance_id"]: r["correct"] for r in read_results(results)["instances"]}
    assert sorted((r["problem"].split("-")[-1], r["success"]) for r in rows) == sorted(
        (f"{n}.pddl", recorded[n]) for n in (2, 3, 4))
    assert all(r["llm_calls"] == 1 for r in rows)


def test_rows_planbench_did_not_judge_are_left_out_and_counted(tmp_path):
    def unjudged(data):
        row = data["instances"][2]
        row.update(llm_raw_response=None)
        row.pop("correct")

    path = small_file(tmp_path, "blocksworld/gpt-4_chat/task_1_plan_generation_zero_shot.json", change=unjudged)
    result = invoke(path, "--problems", SHARED / "planbench/blocksworld/generated_basic", "--json")
    summary = json.loads(result.stdout.strip().splitlines()[-1])
    assert result.exit_code == 0 and summary["total"] == 2 and summary["skipped"] == 1
