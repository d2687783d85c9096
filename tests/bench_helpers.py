"""Small problem folders and a scripted model for bench tests."""

from __future__ import annotations

import shutil
from pathlib import Path

# Not from tests.conftest: Ray workers import this module (tests.ray_helpers), and conftest
# imports pytest, a quarter of a CPU-second in every worker.
DOMAINS = Path(__file__).resolve().parents[1] / "domains"


def problem_folder(tmp_path: Path, count: int = 3, domain: str = "blocksworld") -> Path:
    folder = tmp_path / "problems" / domain
    folder.mkdir(parents=True)
    shutil.copyfile(DOMAINS / domain / "domain.pddl", folder / "domain.pddl")
    for index in range(1, count + 1):
        name = f"p{index:03d}.pddl"
        shutil.copyfile(DOMAINS / domain / "problems" / name, folder / name)
    shutil.copyfile(DOMAINS / domain / "problems" / "meta.json", folder / "meta.json")
    return folder


def plan_reply(messages):
    """A deterministic 'model': proposes the first listed valid action, as a one-step plan."""
    prompt = messages[-1]["content"]
    if "Valid Actions:" not in prompt:  # I/O prompts list no actions
        return "Action Sequence: pick-up(a), stack(a,b)"
    valid = prompt.rsplit("Valid Actions:", 1)[1].split("Goal State:")[0]
    first = next(line[2:].strip() for line in valid.splitlines() if line.startswith("- "))
    return f"Think: go.\nAction Sequence: {first}"


def bench_with_fake_model(tmp_path, home):
    """A Boomerang bench on two shipped problems with the scripted model, run under ``home``."""
    from typer.testing import CliRunner

    from qplan.cli.main import app
    from qplan.llm.fake import scripted

    runner = CliRunner()
    folder = problem_folder(tmp_path, count=2)
    scripted("fh").default = plan_reply
    out = tmp_path / "run"
    env = {"QPLAN_HOME": str(home)}
    result = runner.invoke(app, ["bench", str(folder), str(DOMAINS / "grippers" / "problems" / "p001.pddl"),
                                 "--planner", "boomerang", "--model", "fake/fh", "--out", str(out)], env=env)
    assert result.exit_code == 0, result.stderr
    return out, result
