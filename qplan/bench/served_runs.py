"""Runs whose problem is not a file (a served world's URL, a plugin's URI) on a remote worker.

Such a problem travels as what the user named: the worker opens it itself (connects to the
server, or asks its own copy of the plugin), instead of a file's text that it writes out.
"""

from __future__ import annotations

import os
import socket
import time
from pathlib import Path


def by_name(problem_path: str) -> bool:
    """Whether the problem is named by a URL or a URI rather than a file the driver reads."""
    from qplan.core.urls import served_url

    return served_url(problem_path) is not None or (not Path(problem_path).exists() and ":" in problem_path)


def run_named(spec, shipped, shared: dict, options, error_result) -> dict:
    """As executors.run_shipped, for a problem opened by name on the worker (``options``: the
    run's RunOptions; ``error_result``: the runner's record of a run that could not start)."""
    from qplan.bench.run import run_planner
    from qplan.core.errors import QplanError
    from qplan.domains.load import load_problem

    started = time.time()
    trace_json = None
    try:
        problem = load_problem(shipped.named, None, shared.get("world", "auto"))
        result, trace = run_planner(problem, spec.planner, options)
        trace_json = trace.model_dump_json()
    except QplanError as exc:
        result = error_result(spec, shipped.key, shipped.folder, None, shared, str(exc))
        from qplan.core.errors import WorldServiceError

        if isinstance(exc, WorldServiceError):  # the server is gone: retried on resume, as locally
            result.failure_mode = "infrastructure"
    return {"result": result.model_dump_json(), "trace": trace_json, "started": started,
            "ended": time.time(), "pid": os.getpid(), "host": socket.gethostname()}
