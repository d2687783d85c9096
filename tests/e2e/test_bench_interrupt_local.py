"""Ctrl-C during a bench whose local-model runs are in flight exits 130 (issue 13, item 2).

The bench runs in a subprocess with the real bundled model; SIGINT arrives while its threads
are inside llama.cpp. Before the fix the interpreter's shutdown freed the model under them and
the process died with SIGSEGV (exit 139) after printing the resume line."""

import os
import signal
import subprocess
import sys
import time

import pytest

from tests.bench_helpers import problem_folder
from tests.conftest import ROOT, ctrl_c_works


@pytest.mark.slow
def test_ctrl_c_with_local_model_runs_in_flight_exits_130(tmp_path, qplan_home):
    pytest.importorskip("llama_cpp", reason="llama-cpp-python is not installed (the 'local' extra): "
                        "no local model to interrupt")
    folder = problem_folder(tmp_path, count=2)
    out = tmp_path / "run"
    env = {**os.environ, "PYTHONPATH": str(ROOT), "QPLAN_HOME": str(qplan_home)}
    process = subprocess.Popen(
        [sys.executable, "-m", "qplan", "bench", str(folder), "--planner", "boomerang", "--model",
         "local/gemma3-270m", "--jobs", "2", "--max-steps", "20", "-o", "max_tokens=60", "--out", str(out)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, text=True, preexec_fn=ctrl_c_works)
    try:
        # Both runs start at once; wait until the model has answered at least one call, so
        # the next ones are being decoded when the signal comes.
        log = qplan_home / "llm.sqlite3"
        deadline = time.monotonic() + 240
        while time.monotonic() < deadline and process.poll() is None:
            if log.is_file() and _calls(log) >= 1:
                break
            time.sleep(0.5)
        assert process.poll() is None, process.communicate()[1]
        time.sleep(1.0)
        process.send_signal(signal.SIGINT)
        stdout, stderr = process.communicate(timeout=120)
    finally:
        if process.poll() is None:
            process.kill()
    assert process.returncode == 130, (process.returncode, stderr[-2000:])
    assert "rerun the same command to resume" in stderr
    assert (out / "run.json").is_file()


def _calls(path) -> int:
    import sqlite3

    try:
        with sqlite3.connect(path, timeout=1) as conn:
            return conn.execute("SELECT COUNT(*) FROM calls").fetchone()[0]
    except sqlite3.Error:
        return 0
