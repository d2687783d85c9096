"""The example plugin (examples/qplan-tiles) installed with pip into a fresh environment, and
used from there: listed, solved and benched locally, on Ray, and through serve-world."""

from __future__ import annotations

import json
import shutil
import site
import subprocess
import sys
from pathlib import Path

import pytest

from tests.plugin_helpers import EXAMPLE
from tests.served_helpers import env, serving

pytestmark = pytest.mark.slow
OUTCOME = ("problem", "domain", "planner", "success", "status", "plan", "wmq", "plan_length", "optimal_length",
           "invalid_queries", "repeated_queries", "steps")


@pytest.fixture(scope="module")
def venv(tmp_path_factory) -> Path:
    """A new environment that sees this one's packages (qplan's dependencies) but not the plugin,
    then the plugin installed into it by pip, offline, from a copy of its folder."""
    root = tmp_path_factory.mktemp("venv")
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(root / "env")], check=True, timeout=120)
    python = root / "env" / "bin" / "python"
    purelib = subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                             capture_output=True, text=True, check=True).stdout.strip()
    lines = "".join(f"import site; site.addsitedir({p!r})\n" for p in site.getsitepackages())
    (Path(purelib) / "host-packages.pth").write_text(lines)
    before = run(python, "planners", "--json")
    assert "greedy-unmet" not in before.stdout  # not there before pip puts it there
    source = root / "qplan-tiles"
    shutil.copytree(EXAMPLE, source, ignore=shutil.ignore_patterns("build", "*.egg-info"))  # builds leave files
    pip = subprocess.run([str(python), "-m", "pip", "install", "--no-index", "--no-build-isolation", "--no-deps",
                          "--quiet", str(source)], capture_output=True, text=True, env=env(), timeout=300)
    assert pip.returncode == 0, pip.stderr
    return python


def run(python: Path, *args: str, check: bool = True, **extra: str) -> subprocess.CompletedProcess:
    done = subprocess.run([str(python), "-m", "qplan", *args], capture_output=True, text=True, timeout=600,
                          env=env(**extra))
    if check:
        assert done.returncode == 0, done.stderr
    return done


def outcome(row: dict) -> dict:
    return {k: row[k] for k in OUTCOME}


def results(folder: Path) -> list[dict]:
    rows = [json.loads(line) for line in (folder / "results.jsonl").read_text().splitlines()]
    return sorted((outcome(r) for r in rows), key=lambda r: (r["planner"], r["problem"]))


def test_the_installed_package_is_listed(venv):
    planners = {r["name"]: r for r in json.loads(run(venv, "planners", "--json").stdout)}
    worlds = {r["name"]: r for r in json.loads(run(venv, "worlds", "--json").stdout)["worlds"]}
    assert planners["greedy-unmet"]["package"] == "qplan-tiles"
    assert worlds["tiles"]["package"].startswith("qplan-tiles") and worlds["tiles"]["reads"] == ".tiles"


def test_solve_and_bench_locally_and_through_serve_world_agree(venv, tmp_path):
    problems = EXAMPLE / "problems"
    local = json.loads(run(venv, "solve", str(problems / "p02.tiles"), "--planner", "greedy-unmet", "--budget",
                           "500", "--json").stdout)
    assert local["success"] and local["world_model"] == "tiles"
    run(venv, "bench", str(problems / "p01.tiles"), str(problems / "p02.tiles"), "--planner", "bfs,greedy-unmet",
        "--budget", "2000", "--out", str(tmp_path / "local"))
    with serving(problems / "p02.tiles", python=str(venv)) as served:
        remote = json.loads(run(venv, "solve", served.url, "--planner", "greedy-unmet", "--budget", "500",
                                "--json").stdout)
        run(venv, "bench", served.url, "--planner", "bfs,greedy-unmet", "--budget", "2000",
            "--out", str(tmp_path / "served"))
    assert outcome(remote) == outcome(local) and remote["world_model"] == "served"
    here = [r for r in results(tmp_path / "local") if r["problem"].endswith("p02.tiles")]
    assert here == results(tmp_path / "served") and len(here) == 2 and all(r["success"] for r in here)


def test_bench_on_ray_gives_the_local_results_for_files_and_a_served_world(venv, tmp_path):
    from tests.ray_head import HeadFailed, head_node

    problems = EXAMPLE / "problems"
    files = [str(problems / "p01.tiles"), str(problems / "p02.tiles")]
    common = ["--planner", "bfs,greedy-unmet", "--budget", "2000"]
    try:
        # The head node comes up while the world server starts and the local bench runs.
        with head_node(cpus=2, env={"PYTHONPATH": env()["PYTHONPATH"]}, python=venv, wait=False) as head, \
                serving(problems / "p02.tiles", python=str(venv)) as served:
            run(venv, "bench", *files, *common, "--out", str(tmp_path / "local"))
            head.wait_up()
            ray = ["--executor", "ray", "--ray-address", head.address]
            run(venv, "bench", *files, *common, *ray, "--out", str(tmp_path / "ray"), RAY_AUTH_TOKEN=head.token)
            run(venv, "bench", served.url, *common, *ray, "--out", str(tmp_path / "ray-served"),
                RAY_AUTH_TOKEN=head.token)
    except HeadFailed as exc:
        pytest.fail(str(exc))
    assert results(tmp_path / "ray") == results(tmp_path / "local")
    served_rows = results(tmp_path / "ray-served")
    assert served_rows == [r for r in results(tmp_path / "local") if r["problem"].endswith("p02.tiles")]
