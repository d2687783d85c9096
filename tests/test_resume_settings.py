"""Which runs a bench (and its resume) stands for: duplicated input is one run; a folder holds
runs of one set of settings, judged from its result rows."""

from __future__ import annotations

import json

from tests.bench_helpers import problem_folder
from tests.integrity_helpers import (
    assert_one_error_line,
    cli,
    one_per_run,
)

# -- 2: duplicated input is one run -----------------------------------------------------------

def test_duplicated_input_is_collapsed_before_running(tmp_path, monkeypatch):
    folder = problem_folder(tmp_path, count=2)
    out = tmp_path / "run"
    p1 = folder / "p001.pddl"
    first = cli("bench", p1, p1, folder, "--planner", "bfs,bfs", "--seeds", "1,1", "--out", out)
    assert first.exit_code == 0, first.stderr
    one_per_run(out, 2)
    # The same problems by relative path from elsewhere: nothing to run again.
    monkeypatch.chdir(folder)
    again = cli("bench", "p001.pddl", "./p002.pddl", "--planner", "bfs", "--seeds", "1", "--out", out)
    assert again.exit_code == 0 and "nothing left to run: all 2 runs are already in" in again.stdout
    one_per_run(out, 2)
    report = json.loads(cli("report", out, out, "--format", "json").stdout)
    assert [r["runs"] for r in report["rows"]] == [2]


# -- 6: one budget per folder, judged from the results; report never pools budgets ----------

def test_a_resume_with_other_settings_is_refused_even_without_run_json(tmp_path):
    folder = problem_folder(tmp_path, count=2)
    out = tmp_path / "run"
    assert cli("bench", folder, "--planner", "bfs", "--out", out).exit_code == 0
    (out / "run.json").unlink()
    for extra, needle in ((["--budget", "10"], "budget=20"), (["--accounting", "strict"], "accounting='unique'"),
                          (["--max-steps", "5"], "max_steps=20")):
        refused = cli("bench", folder, "--planner", "bfs", "--out", out, *extra)
        assert refused.exit_code == 2
        assert_one_error_line(refused.stderr, needle, "use another --out")
    other = tmp_path / "run10"
    assert cli("bench", folder, "--planner", "bfs", "--out", other, "--budget", "10").exit_code == 0
    report = json.loads(cli("report", out, other, "--format", "json").stdout)["rows"]
    assert sorted((r["budget"], r["runs"]) for r in report) == [(10, 2), (20, 2)]


def test_a_resume_with_other_planner_options_is_refused(tmp_path):
    folder = problem_folder(tmp_path, count=1)
    out = tmp_path / "run"
    model = ["--model", "fake/x", "--cache", "off"]
    from qplan.llm.fake import scripted
    from tests.bench_helpers import plan_reply

    scripted("x").default = plan_reply
    assert cli("bench", folder, "--planner", "io", *model, "--out", out, "-o", "temperature=0").exit_code == 0
    (out / "run.json").unlink()
    refused = cli("bench", folder, "--planner", "io", *model, "--out", out, "-o", "temperature=1")
    assert refused.exit_code == 2
    assert_one_error_line(refused.stderr, "planner options", "use another --out")


def test_a_dry_run_refuses_the_settings_the_real_run_would_refuse(tmp_path):
    folder = problem_folder(tmp_path, count=2)
    out = tmp_path / "run"
    assert cli("bench", folder, "--planner", "bfs", "--out", out, "--max-steps", "2").exit_code == 0
    same = cli("bench", folder, "--planner", "bfs", "--out", out, "--max-steps", "2", "--dry-run")
    assert same.exit_code == 0 and "2 runs (2 already in" in same.stdout and "0 to run" in same.stdout
    for flags in (["--max-steps", "3"], ["--budget", "5"]):
        dry = cli("bench", folder, "--planner", "bfs", "--out", out, *flags, "--dry-run")
        real = cli("bench", folder, "--planner", "bfs", "--out", out, *flags)
        assert dry.exit_code == real.exit_code == 2
        assert dry.stderr == real.stderr and "use another --out" in dry.stderr and "to run" not in dry.stdout
