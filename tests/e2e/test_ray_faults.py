"""A Ray bench under Ctrl-C at random moments: every time exit 130 (or a bench that finished
first), ``run.json`` ended, the "kept" count equal to the rows, and a resume that ends with
exactly one row per run.

The cluster stopped mid-bench is tests/e2e/test_ray_cluster_stop.py, an address that is not
Ray tests/e2e/test_ray_not_a_cluster.py: one file each, so that pytest-xdist's loadfile can
put them on different workers. This test's head node is the session's throwaway
``ray_cluster`` (tests/conftest.py), which no test stops. The interrupted benches are ``qplan
bench`` processes, as a user's; so are the resumes. (Resuming in this process instead failed
once: a pytest worker that had joined another test's cluster keeps that cluster's auth token,
and Ray refused this one.)
"""

from __future__ import annotations

import random

import pytest

from tests.bench_helpers import problem_folder
from tests.ray_fault_helpers import ctrl_c_trial, env_for

pytest.importorskip("ray")
pytestmark = pytest.mark.slow


def test_ctrl_c_at_random_moments_exits_130_and_resumes_with_one_row_per_run(tmp_path, ray_cluster):
    """Five Ctrl-Cs in a row, each at a random moment of a bench of fast runs (the case that
    used to abort Ray's driver core on a cancel racing a finishing task)."""
    folder = problem_folder(tmp_path, count=4)
    control = tmp_path / "control"
    control.mkdir()
    rng = random.Random(7)
    for attempt in range(5):
        ctrl_c_trial(folder, tmp_path / f"run{attempt}", ray_cluster.address, env_for(ray_cluster, control), rng,
                     total=8)
