"""Every benchmark script, run at its smoke size, still runs and still prints its figures.

The scripts run as child processes, each in a temporary folder of its own (working directory,
TMPDIR, QPLAN_HOME and figures file), so they can run side by side under pytest-xdist. Each
child is forked from one runner that has imported litellm and pddlgym once (tests/smoke_runner.py),
as importing litellm takes seconds; the Ray ones share one head node, as the full benchmarks
each start their own. A script that raises, prints a traceback, or records no figure fails its
test: a refactor that breaks a benchmark breaks `make test`. The script runs are marked slow
but are part of the normal suite, as every slow test is.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.smoke_runner import Runner

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / "benchmarks"
SHARED = ROOT.parent / "shared"
TOOLS = {"common.py", "run_all.py", "compare.py"}  # not benchmarks themselves; tested below
SCRIPTS = sorted(p.name for p in BENCH.glob("*.py") if p.name not in TOOLS)
# These need a Ray head node (the session's ray_cluster, 10-30 s to start on 2 cores): their own slow test.
RAY = {"ray_executor.py": [], "bench_overhead.py": ["--executor", "ray"], "ray_faults.py": []}
LOCAL_ARGS = {"bench_overhead.py": ["--executor", "local"]}
# Scripts whose input is the paper's data in ../shared (absent from a bare clone).
NEEDS_SHARED = {"classical_planbench.py", "paper_boomerang_replay.py", "paper_replay.py", "ray_executor.py",
                "planbench_compare.py"}


@pytest.fixture(scope="module")
def runner():
    started = Runner({**os.environ, "PYTHONPATH": str(ROOT)})
    yield started
    started.close()


@pytest.fixture
def ray_head(ray_cluster):
    """The session's head (tests/conftest.py), as ``common.ray_cluster`` would start it."""
    return ray_cluster


def run_smoke(tmp_path: Path, script: str, *extra: str, folder: Path = BENCH, runner: Runner,
              timeout: float = 300, env: dict[str, str] | None = None) -> tuple[str, list[dict]]:
    if script in NEEDS_SHARED and not (SHARED / "planbench").is_dir():
        pytest.skip(f"{script} reads ../shared (PlanBench, the paper's runs), absent beside this checkout")
    figures = tmp_path / "figures.jsonl"
    (tmp_path / "tmp").mkdir()
    env = {**os.environ, **(env or {}), "QPLAN_BENCH_FIGURES": str(figures), "QPLAN_HOME": str(tmp_path / "home"),
           "TMPDIR": str(tmp_path / "tmp"), "PYTHONPATH": os.pathsep.join([str(ROOT), str(BENCH)])}
    done = runner.run(folder / script, ["--smoke", *extra], cwd=tmp_path, env=env, timeout=timeout)
    assert done.returncode == 0, (f"{script} --smoke exited {done.returncode}:\n{done.stdout[-2000:]}\n"
                                  f"{done.stderr[-3000:]}")
    assert "Traceback" not in done.stderr, done.stderr[-3000:]
    rows = [json.loads(line) for line in figures.read_text().splitlines()] if figures.exists() else []
    skipped = [r["skipped"] for r in rows if "skipped" in r]
    assert not skipped, f"{script} skipped: {skipped}"
    assert rows, f"{script} --smoke recorded no figure; it printed:\n{done.stdout[-2000:]}"
    return done.stdout, rows


def check_figures(stdout: str, rows: list[dict]) -> None:
    for row in rows:
        assert f"figure {row['name']} = " in stdout, row
        assert math.isfinite(row["value"]) and row["unit"], row
        if row["ratio"] is not None:
            assert row["compared_with"] and math.isfinite(row["ratio"]) and row["ratio"] > 0, row
    names = [r["name"] for r in rows]
    assert len(names) == len(set(names)), f"a figure recorded twice: {sorted(names)}"


# Figures a script must record even at smoke size: the peers' (installed by the bench extra, which
# make install includes) are the point of world_peers.py.
REQUIRED = {
    "world_peers.py": [f"world.{g}.{w}.successors_per_s" for g in ("shipped", "ipc")
                       for w in ("sas", "pddlgym", "pyperplan", "mimir_grounded", "mimir_lifted", "fast_downward")],
    "help_time.py": ["startup.qplan_help", "startup.import_qplan"],
    "report_scale.py": ["report.time", "report.peak_memory"],
    "bench_overhead.py": ["bench_overhead.local_jobs1.per_run", "bench_overhead.local_jobs2.per_run",
                          "bench_throughput.jobs4"],
    "classical_overhead.py": ["classical.qplan_solve.wall"],
    "paper_boomerang_replay.py": ["paper_boomerang.paper.replays_per_s"],
    # AutoToS's and ToS's rows of the comparison table, from the first setting's logs.
    "planbench_compare.py": ["autotos:gpt4-noval success on the common problems", "tos:gpt4-noval WMQ per problem"],
}


@pytest.mark.slow  # 1-15 s each: a child Python importing qplan, pddlgym or litellm
@pytest.mark.parametrize("script", [s for s in SCRIPTS if s not in RAY or s in LOCAL_ARGS])
def test_benchmark_runs_at_smoke_size_and_prints_its_figures(tmp_path, runner, script):
    stdout, rows = run_smoke(tmp_path, script, *LOCAL_ARGS.get(script, []), runner=runner)
    check_figures(stdout, rows)
    assert all(r["smoke"] for r in rows)
    missing = set(REQUIRED.get(script, [])) - {r["name"] for r in rows}
    assert not missing, f"{script} did not record {sorted(missing)}:\n{stdout[-3000:]}"


def test_every_script_is_in_the_driver_list():
    listed = {line.split('"')[1] for line in (BENCH / "run_all.py").read_text().splitlines()
              if line.strip().startswith('("') and '.py"' in line}
    assert set(SCRIPTS) == listed


@pytest.mark.slow
def test_the_driver_writes_one_table_and_compare_prints_each_change(tmp_path):
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), str(BENCH)]), "TMPDIR": str(tmp_path)}
    for out in ("a", "b"):
        done = subprocess.run([sys.executable, str(BENCH / "run_all.py"), "--smoke", "--only", "help_time.py",
                               "--out", str(tmp_path / out)], env=env, capture_output=True, text=True, timeout=120)
        assert done.returncode == 0, done.stdout + done.stderr
    report = json.loads((tmp_path / "a" / "benchmarks.json").read_text())
    assert report["machine"]["cores"] == os.cpu_count() and len(report["machine"]["load_after"]) == 3
    assert report["versions"]["python"] and report["commit"]
    assert [s["status"] for s in report["scripts"]] == ["ok"]
    names = [f["name"] for f in report["figures"]]
    assert "startup.qplan_help" in names
    table = (tmp_path / "a" / "benchmarks.md").read_text()
    assert "| `startup.qplan_help` |" in table and "load average" in table
    done = subprocess.run([sys.executable, str(BENCH / "compare.py"), str(tmp_path / "a" / "benchmarks.json"),
                           str(tmp_path / "b" / "benchmarks.json")], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    lines = {line.split()[0]: line for line in done.stdout.splitlines() if line.startswith("startup.")}
    assert set(lines) == {n for n in names}
    assert "%" in lines["startup.qplan_help"]


def test_the_driver_fails_when_a_script_fails(tmp_path):
    probe = tmp_path / "bench"
    probe.mkdir()
    for name in ("run_all.py", "common.py"):
        (probe / name).write_text((BENCH / name).read_text())
    # The driver's own list names every script; here each is a copy that raises, as a broken one would.
    for script in SCRIPTS:
        (probe / script).write_text("from common import options\noptions(None)\nraise AttributeError('gone')\n")
    (probe / "compare.py").write_text("")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), str(probe)]), "TMPDIR": str(tmp_path)}
    done = subprocess.run([sys.executable, str(probe / "run_all.py"), "--smoke", "--only", "help_time.py",
                           "--out", str(tmp_path / "out")], env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 1 and "failed: help_time.py" in done.stdout, done.stdout + done.stderr
    assert "AttributeError: gone" in (tmp_path / "out" / "logs" / "help_time.log").read_text()
    report = json.loads((tmp_path / "out" / "benchmarks.json").read_text())
    assert report["scripts"][0]["status"] == "failed"


def test_every_script_takes_smoke_and_uses_the_shared_module():
    for script in SCRIPTS:
        text = (BENCH / script).read_text()
        assert "from common import" in text and "options(" in text, f"{script} bypasses benchmarks/common.py"
        assert "record(" in text, f"{script} records no figure"


@pytest.mark.slow
def test_a_script_that_raises_fails_its_smoke_run(tmp_path, runner):
    probe = tmp_path / "probe"
    probe.mkdir()
    (probe / "broken.py").write_text("from common import options, record\noptions(None)\n"
                                     "raise AttributeError('gone')\n")
    with pytest.raises(AssertionError, match="AttributeError: gone"):
        run_smoke(tmp_path, "broken.py", folder=probe, runner=runner)


@pytest.mark.slow
def test_a_script_that_records_nothing_fails_its_smoke_run(tmp_path, runner):
    probe = tmp_path / "probe"
    probe.mkdir()
    (probe / "quiet.py").write_text("from common import options\noptions(None)\nprint('42 per second')\n")
    with pytest.raises(AssertionError, match="recorded no figure"):
        run_smoke(tmp_path, "quiet.py", folder=probe, runner=runner)


@pytest.mark.slow
@pytest.mark.parametrize("script", sorted(RAY))
def test_ray_benchmark_runs_at_smoke_size_and_prints_its_figures(tmp_path, runner, ray_head, script):
    stdout, rows = run_smoke(tmp_path, script, *RAY[script], "--ray-address", ray_head.address, runner=runner,
                             env={"RAY_AUTH_TOKEN": ray_head.token})
    check_figures(stdout, rows)
