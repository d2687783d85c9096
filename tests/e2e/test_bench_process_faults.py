"""A bench as a process under faults: kill -9, SIGTERM, a second bench on the same folder.

Each case asserts its exit code, one ``qplan:`` line on stderr, one result per planned run and
that no process is left behind (every descendant carries a tag in its environment, found
through /proc)."""

from __future__ import annotations

import json
import os
import shutil
import signal

import pytest

from qplan.bench.results import ResultsFile
from qplan.bench.rundir import RunDirLock
from tests.bench_helpers import problem_folder
from tests.integrity_helpers import (
    P1,
    assert_no_process_left,
    assert_one_error_line,
    cli,
    new_tag,
    one_per_run,
    rows,
    slow_problem,
    spawn,
    tagged,
    wait_until,
)

# -- 1, 3: one bench per folder; SIGTERM and kill -9 leave nothing running ------------------

def _slow_bench(tmp_path):
    folder = problem_folder(tmp_path, count=3)
    slow_problem(folder, "zslow1.pddl")
    slow_problem(folder, "zslow2.pddl")
    out = tmp_path / "run"
    args = ["bench", str(folder), "--planner", "classical:astar-blind", "--budget", "100000000",
            "--jobs", "2", "--deadline", "20", "--out", str(out)]
    return folder, out, args


def _with_deadline(args: list[str], seconds: str) -> list[str]:
    at = args.index("--deadline") + 1
    return [*args[:at], seconds, *args[at + 1:]]


def _wait_for_fast_downward(tag: str, out) -> None:
    assert wait_until(lambda: (out / "results.jsonl").exists()
                      and len((out / "results.jsonl").read_text().splitlines()) >= 3, 180), tagged(tag)
    assert wait_until(lambda: sum("downward" in cmd for _, cmd in tagged(tag)) >= 2, 60), tagged(tag)


@pytest.mark.slow
def test_kill_9_leaves_no_process_and_resume_gives_one_result_per_run(tmp_path, qplan_home):
    _, out, args = _slow_bench(tmp_path)
    tag = new_tag()
    proc = spawn(args, qplan_home, tag)
    try:
        _wait_for_fast_downward(tag, out)
        # A second bench on the folder in use is refused, and runs nothing.
        second = cli(*args)
        assert second.exit_code == 2
        assert_one_error_line(second.stderr, "in use by another qplan bench", f"process {proc.pid}")
        proc.kill()
        proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert_no_process_left(tag)  # pool workers, the resource tracker and Fast Downward included
    assert len(rows(out)) == 3

    tag2 = new_tag()
    # The lock died with the killed bench. The resume waits out the two slow runs' --deadline:
    # a shorter one than the killed bench's, which had to outlast the checks made under it.
    resumed = spawn(_with_deadline(args, "6"), qplan_home, tag2)
    _, stderr = resumed.communicate(timeout=300)
    # The two slow runs end at their deadline: infrastructure errors, to be retried next time.
    assert resumed.returncode == 1, stderr
    assert_one_error_line(stderr, "2 runs ended in an infrastructure error")
    one_per_run(out, 5)
    slow = [r for r in rows(out) if r.problem.endswith("zslow1.pddl") or r.problem.endswith("zslow2.pddl")]
    assert {r.failure_mode for r in slow} == {"deadline"}
    assert_no_process_left(tag2)


@pytest.mark.slow
def test_sigterm_behaves_like_ctrl_c_and_exits_143(tmp_path, qplan_home):
    _, out, args = _slow_bench(tmp_path)
    tag = new_tag()
    proc = spawn(args, qplan_home, tag)
    try:
        _wait_for_fast_downward(tag, out)
        proc.send_signal(signal.SIGTERM)
        _, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 143, stderr
    assert_one_error_line(stderr, "terminated", "rerun the same command to resume")
    assert ResultsFile(out / "results.jsonl").repair() == 0
    one_per_run(out, 3)
    assert json.loads((out / "run.json").read_text())["sessions"][-1]["ended"]
    assert_no_process_left(tag)
    # The lock went with it: the folder can be taken again at once.
    with RunDirLock(out):
        pass


def test_the_lock_is_refused_while_held_and_released_on_an_error(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "results.jsonl").symlink_to("/dev/full")
    with RunDirLock(out):
        refused = cli("bench", P1, "--planner", "bfs", "--out", out)
        assert refused.exit_code == 2
        assert_one_error_line(refused.stderr, "in use by another qplan bench", f"process {os.getpid()}")
    failed = cli("bench", P1, "--planner", "bfs", "--out", out)  # fails on the full file...
    assert failed.exit_code == 2 and "no space left" in failed.stderr
    with RunDirLock(out):  # ...and still lets go of the folder
        pass


@pytest.mark.slow
def test_workers_survive_nothing_after_a_normal_bench(tmp_path, qplan_home):
    folder = problem_folder(tmp_path, count=2)
    tag = new_tag()
    proc = spawn(["bench", str(folder), "--planner", "classical", "--jobs", "2", "--out", str(tmp_path / "run")],
                 qplan_home, tag)
    _, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 0, stderr
    assert_no_process_left(tag)
    shutil.rmtree(tmp_path / "run")
