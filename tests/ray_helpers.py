"""What the Ray tests' worker processes need: the scripted model, set up in each of them.

``setup_workers`` is given to Ray as the runtime_env's ``worker_process_setup_hook``. Tests
steer the workers through files in the folder named by QPLAN_TEST_CONTROL (the driver's
QPLAN_* variables reach the workers, see qplan.bench.executors.ray_session): while ``die`` exists, a
model call kills its worker process, as a crash or an OOM kill would; ``latency`` holds the
seconds each reply takes.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

from qplan.llm.fake import scripted
from tests.bench_helpers import plan_reply

MODEL = "fake/ray"


def control() -> Path | None:
    folder = os.environ.get("QPLAN_TEST_CONTROL")
    return Path(folder) if folder else None


def reply(messages):
    folder = control()
    if folder is not None:
        if (folder / "die").exists():
            os._exit(17)
        latency = folder / "latency"
        if latency.exists():
            time.sleep(float(latency.read_text() or 0))
    return plan_reply(messages)


def setup_workers() -> None:
    scripted(MODEL.split("/", 1)[1]).default = reply


def runtime_env() -> dict:
    return {"worker_process_setup_hook": "tests.ray_helpers.setup_workers"}
