"""A Ray bench whose cluster is stopped mid-bench: one line naming the fault with a resume
hint, exit 1, ``run.json`` ended, the "kept" count equal to the rows, and a resume on a new
cluster that ends with exactly one row per run. Only the head nodes started here are stopped.
"""

from __future__ import annotations

import pytest

from tests.bench_helpers import problem_folder
from tests.ray_fault_helpers import head_stop_trial
from tests.ray_head import HeadFailed, head_node

pytest.importorskip("ray")
pytestmark = pytest.mark.slow


def test_the_cluster_stopped_mid_bench_is_one_line_and_the_bench_resumes_on_a_new_one(tmp_path):
    folder = problem_folder(tmp_path, count=4)
    control = tmp_path / "control"
    control.mkdir()
    try:
        head_stop_trial(folder, tmp_path / "run", control, head_node, total=8)
    except HeadFailed as exc:
        pytest.fail(str(exc))
