"""``qplan generate``: a folder with older problems is refused unless --force; the search it names."""

import json

from typer.testing import CliRunner

from qplan.cli.main import app
from tests.conftest import DOMAINS

runner = CliRunner()


def test_generate_refuses_a_folder_with_older_problems_and_force_replaces_them(tmp_path):
    out = tmp_path / "set"
    assert runner.invoke(app, ["generate", "blocksworld", "--count", "5", "--out", str(out)]).exit_code == 0
    again = runner.invoke(app, ["generate", "blocksworld", "--count", "3", "--seed", "1", "--out", str(out)])
    assert again.exit_code == 2 and "already holds" in again.stderr and "--force" in again.stderr
    assert sorted(p.name for p in out.glob("p*.pddl")) == [f"p00{i}.pddl" for i in range(1, 6)]  # untouched
    forced = runner.invoke(app, ["generate", "blocksworld", "--count", "3", "--seed", "1", "--out", str(out), "--force"])
    assert forced.exit_code == 0, forced.stderr
    meta = json.loads((out / "meta.json").read_text())
    assert sorted(p.name for p in out.glob("p*.pddl")) == sorted(meta["problems"]) == ["p001.pddl", "p002.pddl",
                                                                                     "p003.pddl"]


def test_generate_help_and_cooking_meta_name_the_search_that_is_used(tmp_path):
    text = " ".join(runner.invoke(app, ["generate", "--help"]).stdout.split())
    assert "A* search over the simulator" in text and "breadth-first" not in text
    meta = json.loads((DOMAINS / "cooking" / "problems" / "meta.json").read_text())
    assert meta["optimal_planner"].startswith("A*")
