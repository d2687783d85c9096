"""What a resumed bench may reuse: runs of the same settings, minus infrastructure errors.

The results themselves are the record (run.json can be deleted or edited): every row already
in the folder must have been measured with the budget, accounting, decision limit and planner
options of the bench that resumes it.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path

from qplan.bench.keys import latest_per_run, result_key
from qplan.bench.run import INFRASTRUCTURE
from qplan.core.errors import UsageError
from qplan.core.records import RunResult
from qplan.core.settings import ROW_FIELDS, RunSettings


def is_infrastructure_error(result: RunResult) -> bool:
    """The run ended because the model's server, the network or the clock failed."""
    if result.status != "error":
        return False
    if result.failure_mode in INFRASTRUCTURE:
        return True
    # Rows written before failure modes told them apart: the LLM layer's failure message.
    return result.failure_mode == "error" and (result.error or "").startswith("model ")


def check_settings(results: Iterable[RunResult], out: Path, settings: RunSettings) -> None:
    """Refuse a resume whose settings differ from those of any row already in ``out``."""
    for r in results:
        for name in ROW_FIELDS:
            value, wanted = getattr(r, name), getattr(settings, name)
            if value is None and name in ("max_steps", "planner_options"):
                continue  # rows written before results recorded it
            if _canonical(value) != _canonical(wanted):
                what = "planner options" if name == "planner_options" else f"{name}="
                shown = f"{what} {value}" if name == "planner_options" else f"{what}{value!r}"
                expected = wanted if name == "planner_options" else repr(wanted)
                raise UsageError(f"{out} holds runs with {shown} (in results.jsonl), not {expected}; "
                                 "use another --out")


def _canonical(value) -> str:
    return json.dumps(value, sort_keys=True, default=str)


def finished_keys(results: Iterable[RunResult], retry_errors: bool = True) -> set[str]:
    """Keys of the runs a resume skips: all, or all but those whose last row is an infrastructure error."""
    return {result_key(r) for r in latest_per_run(results) if not (retry_errors and is_infrastructure_error(r))}
