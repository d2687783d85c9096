"""What the CLI says: its version, names that say the domain, counts in English, live traces,
bad problems refused before any folder is made."""

import json
import shutil

from typer.testing import CliRunner

from qplan.cli.main import app
from qplan.core.records import RunResult
from qplan.llm.fake import scripted
from tests.bench_helpers import bench_with_fake_model, problem_folder
from tests.conftest import DOMAINS

runner = CliRunner()


def test_version():
    import qplan

    out = runner.invoke(app, ["--version"])
    assert out.exit_code == 0 and out.stdout.strip() == f"qplan {qplan.__version__}"


def test_names_say_the_domain_and_rows_name_their_trace_and_run(tmp_path):
    out, result = bench_with_fake_model(tmp_path, tmp_path / "home")
    assert "boomerang s0 blocksworld p001.pddl:" in result.stderr
    assert "boomerang s0 grippers p001.pddl:" in result.stderr
    assert "start boomerang s0 blocksworld p001.pddl" in result.stderr  # said before the run ends
    names = sorted(p.name for p in (out / "traces").iterdir())
    assert any(n.startswith("boomerang-blocksworld-p001-s0-") for n in names)
    assert any(n.startswith("boomerang-grippers-p001-s0-") for n in names)
    rows = [RunResult.model_validate_json(line) for line in (out / "results.jsonl").read_text().splitlines()]
    for row in rows:
        trace = json.loads((out / row.trace_file).read_text())
        assert trace["run_id"] == row.run_id and trace["problem"] == row.problem
    assert len({r.run_id for r in rows}) == 3


def test_bench_rejects_a_malformed_problem_before_making_folders(tmp_path):
    bad = tmp_path / "bad"
    bad.mkdir()
    shutil.copyfile(DOMAINS / "blocksworld" / "domain.pddl", bad / "domain.pddl")
    (bad / "p1.pddl").write_text("(define (problem broken")
    out = tmp_path / "run"
    done = runner.invoke(app, ["bench", str(bad), "--planner", "classical", "--out", str(out)])
    assert done.exit_code == 2 and not out.exists()


def test_counts_read_as_english(tmp_path):
    folder = problem_folder(tmp_path, count=1)
    done = runner.invoke(app, ["bench", str(folder), "--planner", "classical", "--out", str(tmp_path / "r")])
    assert "1 run finished" in done.stdout and "1 runs" not in done.stdout
    scripted("one").default = "Action Sequence: pick-up(z)"
    solved = runner.invoke(app, ["solve", str(folder / "p001.pddl"), "--planner", "boomerang", "--model",
                                 "fake/one", "--max-steps", "1", "-o", "format_retries=0"])
    assert "within 1 decision" in solved.stderr and "1 decisions" not in solved.stderr


def test_live_trace_shows_decisions_and_unreadable_replies():
    from rich.console import Console

    from qplan.cli.display import LiveTrace
    from qplan.core.records import LLMCallEvent, StepEvent

    console = Console(record=True, width=120)
    live = LiveTrace(console, 20)
    live(LLMCallEvent(model="fake/x", purpose="propose", step=2, attempt=1, prompt_tokens=5, completion_tokens=3))
    live(StepEvent(index=2, feedback="no action", data={"unparseable": True}))
    text = console.export_text()
    assert "decision 3 propose format re-prompt 1" in text and "decision 3 reply unreadable" in text
