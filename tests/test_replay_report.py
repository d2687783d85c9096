import csv
import io
import json
from html.parser import HTMLParser

import pytest
from typer.testing import CliRunner

from qplan.bench.report.metrics import success_curve, table
from qplan.cli.main import app
from qplan.core.records import RunResult
from qplan.llm.fake import scripted
from tests.bench_helpers import problem_folder
from tests.planner_helpers import PLAN, small_problem

runner = CliRunner()
SEQ = "Reflect: ok.\nThink: ok.\nAction Sequence: "


def solved_trace(tmp_path):
    problem = tmp_path / "small.pddl"
    small_problem(tmp_path)
    scripted("rec").enqueue(SEQ + "unstack(a,b), pick-up(b)", SEQ + ", ".join(PLAN))
    trace = tmp_path / "trace.json"
    result = runner.invoke(app, ["solve", str(problem), "--domain", "domains/blocksworld/domain.pddl",
                                 "--planner", "boomerang", "--model", "fake/rec", "--trace", str(trace), "--json"])
    assert result.exit_code == 0, result.stderr
    return trace, json.loads(result.stdout)


def test_replay_renders_queries_prompts_replies_and_feedback(tmp_path):
    trace, _ = solved_trace(tmp_path)
    out = runner.invoke(app, ["replay", str(trace)])
    assert out.exit_code == 0, out.stderr
    text = " ".join(out.stdout.split())  # rich wraps long lines
    assert "boomerang with fake/rec" in text
    assert "query" in text and "unstack(a,b)" in text and "refused" in text
    assert "reply:" in text and "Action Sequence:" in text
    assert "feedback: The action pick-up(b) at index 1" in text
    assert "end: solved, plan of 4 steps" in text


def test_replay_json_and_step_mode(tmp_path):
    trace, _ = solved_trace(tmp_path)
    lines = runner.invoke(app, ["replay", str(trace), "--json"]).stdout.splitlines()
    kinds = [json.loads(line)["kind"] for line in lines]
    assert kinds.count("llm") == 2 and "query" in kinds and "step" in kinds
    stepped = runner.invoke(app, ["replay", str(trace), "--step"], input="\n\n")  # two keys, then end of input
    assert stepped.exit_code == 0 and "end:" not in stepped.stdout and "llm propose" in stepped.stdout


def test_rerun_reproduces_a_recorded_run_from_the_cache(tmp_path):
    trace, recorded = solved_trace(tmp_path)
    assert scripted("rec").queue == type(scripted("rec").queue)()  # nothing left: a rerun must use the cache
    out = runner.invoke(app, ["replay", str(trace), "--rerun"])
    assert out.exit_code == 0, out.stderr
    assert f"reproduced: solved, wmq {recorded['wmq']}, 2 LLM calls" in out.stdout


def test_rerun_fails_loudly_on_a_tampered_trace(tmp_path):
    trace, _ = solved_trace(tmp_path)
    data = json.loads(trace.read_text())
    first_query = next(e for e in data["events"] if e["kind"] == "query")
    first_query["query"]["action"] = "pick-up(c)"
    trace.write_text(json.dumps(data))
    out = runner.invoke(app, ["replay", str(trace), "--rerun"])
    assert out.exit_code == 1 and "does not reproduce" in out.stderr and "query 1 differs" in out.stderr


def test_corrupt_trace_is_one_line(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{not a trace")
    out = runner.invoke(app, ["replay", str(bad)])
    assert out.exit_code == 2 and out.stderr.startswith("qplan: cannot read trace") and out.stderr.count("\n") == 1
    out = runner.invoke(app, ["replay", str(tmp_path / "none.json")])
    assert out.exit_code == 2 and "trace file not found" in out.stderr
    out = runner.invoke(app, ["replay", str(tmp_path)])
    assert out.exit_code == 2 and "is a folder; replay takes one file" in out.stderr and out.stderr.count("\n") == 1


def result(planner, problem, success, wmq, *, domain="blocksworld", calls=0, prompt=0, completion=0, cost=None,
           plan_length=4, optimal=4, status=None):
    return RunResult(problem=problem, domain=domain, planner=planner, model="fake/m" if calls else None,
                     success=success, status=status or ("solved" if success else "step_limit"), wmq=wmq, budget=20,
                     plan=["x"] * (plan_length if success else 0), plan_length=plan_length if success else 0,
                     optimal_length=optimal, llm_calls=calls, prompt_tokens=prompt, completion_tokens=completion,
                     cost_usd=cost)


HAND = [
    result("boomerang", "p1", True, 4, calls=1, prompt=100, completion=10, cost=0.01),
    result("boomerang", "p2", True, 9, calls=3, prompt=300, completion=30, cost=0.03, plan_length=6),
    result("boomerang", "p3", False, 20, calls=5, prompt=500, completion=50, cost=0.05),
    result("boomerang", "p4", True, 2, calls=1, prompt=100, completion=10, cost=0.01, plan_length=2, optimal=2),
    result("classical", "p1", True, 8),
    result("classical", "p2", False, 25, status="budget_exhausted"),
]


def write_run(tmp_path, rows):
    folder = tmp_path / "run"
    folder.mkdir()
    (folder / "results.jsonl").write_text("".join(r.model_dump_json() + "\n" for r in rows))
    return folder


def test_report_numbers_on_a_hand_checked_file(tmp_path):
    rows = {(r.planner): r for r in table(HAND)}
    b = rows["boomerang"]
    assert b.runs == 4 and b.success == 0.75
    assert b.mean_wmq == 35 / 4 and b.median_wmq == 6.5
    assert b.optimality == 0.5  # p1 (4 of 4) and p4 (2 of 2); p2 took 6 against 4
    assert b.mean_llm_calls == 2.5 and b.mean_prompt_tokens == 250 and b.mean_completion_tokens == 25
    assert abs(b.cost_usd - 0.10) < 1e-9
    c = rows["classical"]
    assert c.success == 0.5 and c.mean_wmq == 16.5 and c.cost_usd == 0.0
    curve = dict(success_curve([r for r in HAND if r.planner == "boomerang"]))
    assert curve[1] == 0 and curve[2] == 0.25 and curve[4] == 0.5 and curve[9] == 0.75 and curve[20] == 0.75


def test_report_formats(tmp_path):
    folder = write_run(tmp_path, HAND)
    md = runner.invoke(app, ["report", str(folder), "--format", "markdown"]).stdout
    # Wilson 95 % interval of 3 of 4 worked by hand: centre 0.6275, half-width 0.3269.
    assert ("| blocksworld | boomerang | fake/m | 4 | 0.750 | 0.30-0.95 | 8.75 | 8.75 | 6.50 | 0.500 | 2.50 | 250 | 25 "
            "| 0.1000 |") in md
    # classical: 8 queries solved, 25 failed -> capped (8 + 20) / 2 = 14, uncapped (8 + 25) / 2 = 16.5
    assert "| blocksworld | classical | - | 2 | 0.500 | 0.09-0.91 | 16.50 | 14.00 |" in md
    rows = list(csv.DictReader(io.StringIO(runner.invoke(app, ["report", str(folder), "--format", "csv"]).stdout)))
    assert rows[0]["planner"] == "boomerang" and float(rows[0]["success"]) == 0.75
    data = json.loads(runner.invoke(app, ["report", str(folder), "--format", "json", "--reference", "paper"]).stdout)
    assert data["rows"][1]["planner"] == "classical"
    assert {r["planner"] for r in data["reference"]} == {"boomerang (paper)", "classical (paper)"}
    table_out = runner.invoke(app, ["report", str(folder)])
    assert table_out.exit_code == 0 and "boomerang" in table_out.stdout
    bad = runner.invoke(app, ["report", str(folder), "--format", "xml"])
    assert bad.exit_code == 2 and "unknown format" in bad.stderr
    assert runner.invoke(app, ["report", str(tmp_path / "none")]).exit_code == 2


class Links(HTMLParser):
    def __init__(self):
        super().__init__()
        self.refs, self.tags = [], []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        for name, value in attrs:
            if name in ("src", "href"):
                self.refs.append(value)


def test_plots_and_html_are_valid_and_self_contained(tmp_path):
    folder = write_run(tmp_path, HAND)
    plots, page = tmp_path / "plots", tmp_path / "report.html"
    out = runner.invoke(app, ["report", str(folder), "--plots", str(plots), "--html", str(page), "--reference", "paper"])
    assert out.exit_code == 0, out.stderr
    pngs, svgs = sorted(plots.glob("*.png")), sorted(plots.glob("*.svg"))
    assert len(pngs) == len(svgs) == 4
    for png in pngs:
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    for svg in svgs:
        head = svg.read_text()[:400]
        assert "<svg" in head and 'xmlns="http://www.w3.org/2000/svg"' in head
    text = page.read_text()
    parser = Links()
    parser.feed(text)
    assert parser.tags.count("img") == 4 and "table" in parser.tags
    assert parser.refs and all(ref.startswith("data:image/png;base64,") for ref in parser.refs)
    assert "http://" not in text and "https://" not in text
    assert text.startswith("<!DOCTYPE html>") and text.rstrip().endswith("</html>")


def test_report_on_a_real_bench(tmp_path):
    folder = problem_folder(tmp_path, count=3)
    assert runner.invoke(app, ["bench", str(folder), "--planner", "classical", "--out", str(tmp_path / "b")]).exit_code == 0
    out = runner.invoke(app, ["report", str(tmp_path / "b"), "--format", "json"])
    row = json.loads(out.stdout)["rows"][0]
    assert row["runs"] == 3 and row["planner"] == "classical" and row["optimality"] is not None


ESCAPES = "\x1b]0;PWNTITLE\x07\x1b[31m"


@pytest.mark.slow
def test_replay_shows_terminal_escapes_from_a_reply_escaped(tmp_path):
    problem = tmp_path / "small.pddl"
    small_problem(tmp_path)
    scripted("esc").enqueue(SEQ + "unstack(a,b) " + ESCAPES, SEQ + ", ".join(PLAN))
    trace = tmp_path / "trace.json"
    solved = runner.invoke(app, ["solve", str(problem), "--domain", "domains/blocksworld/domain.pddl",
                                 "--planner", "boomerang", "--model", "fake/esc", "--trace", str(trace), "--json"])
    assert solved.exit_code == 0, solved.stderr
    for args in (["replay", str(trace)], ["replay", str(trace), "--full"], ["llm", "log", "--full"],
                 ["llm", "log"]):
        out = runner.invoke(app, args)
        assert out.exit_code == 0, out.stderr
        assert "\x1b" not in out.stdout and "\x07" not in out.stdout, args
        if "--full" in args or args[0] == "replay":
            assert "PWNTITLE" in out.stdout and "\\x1b" in out.stdout, args


def test_replay_step_with_stdin_closed_or_at_its_end_ends_cleanly(tmp_path, monkeypatch):
    import subprocess
    import sys

    import typer

    from qplan.cli import replay as replay_cli

    trace, _ = solved_trace(tmp_path)
    done = subprocess.run(f'"{sys.executable}" -m qplan replay "{trace}" --step <&-', shell=True,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "internal error" not in done.stderr

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    def ctrl_d():
        raise EOFError  # what click's getchar raises for Ctrl-D on a terminal

    monkeypatch.setattr(sys, "stdin", Terminal())
    monkeypatch.setattr(typer, "getchar", ctrl_d)
    errors = io.StringIO()
    monkeypatch.setattr(sys, "stderr", errors)
    assert replay_cli._pause() is False
    assert "q: quit" in errors.getvalue()  # a terminal user is told what the wait is for


def test_replay_of_a_plan_file_says_what_a_trace_is_without_quoting_it(tmp_path):
    plan = tmp_path / "plan.txt"
    plan.write_text("unstack(a,c)\nput-down(a)\n")
    out = runner.invoke(app, ["replay", str(plan)])
    assert out.exit_code == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "not JSON" in lines[0] and "RUN_DIR/traces/" in lines[0]
    assert "unstack" not in out.stderr and "input_value" not in out.stderr


def test_replay_of_a_damaged_planbench_results_file_is_one_line_without_its_text(tmp_path):
    results = tmp_path / "task_1_plan_generation.json"
    results.write_text(json.dumps({"task": "t1", "engine": "gpt-4_chat", "domain": "blocksworld",
                                   "instances": [{"instance_id": 2, "query": "SECRET-PROMPT", "llm_raw_response": "x"}]}))
    out = runner.invoke(app, ["replay", str(results)])
    assert out.exit_code == 2
    lines = out.stderr.strip().splitlines()
    # PlanBench results files are replayed (qplan.bench.replay.planbench); this one lacks verdicts.
    assert len(lines) == 1 and "instance 2 has no recorded verdict" in lines[0]
    assert "SECRET-PROMPT" not in out.stderr + out.stdout
    assert "SECRET-PROMPT" not in out.stderr
