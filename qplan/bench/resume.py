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


def is_infrastructure_error(result: RunResult) -> bool:
    """The run ended because the model's server, the network or the clock failed."""
    if result.status != "error":
        return False
    if result.failure_mode in INFRASTRUCTURE:
        return True
    # Rows written before failure modes told them apart: the LLM layer's failure message.
    return result.failure_mode == "error" and (result.error or "").startswith("model ")


def check_settings(results: Iterable[RunResult], out: Path, settings: dict) -> None:
    """Refuse a resume whose settings differ from those of any row already in ``out``."""
    wanted_options = json.dumps(settings["planner_options"], sort_keys=True, default=str)
    for r in results:
        found = {"budget": r.budget, "accounting": r.accounting}
        if r.max_steps is not None:
            found["max_steps"] = r.max_steps
        for name, value in found.items():
            if value != settings[name]:
                raise UsageError(f"{out} holds runs with {name}={value!r} (in results.jsonl), not "
                                 f"{settings[name]!r}; use another --out")
        if r.planner_options is not None and json.dumps(r.planner_options, sort_keys=True, default=str) != wanted_options:
            raise UsageError(f"{out} holds runs with planner options {r.planner_options} (in results.jsonl), not "
                             f"{settings['planner_options']}; use another --out")


def finished_keys(results: Iterable[RunResult], retry_errors: bool = True) -> set[str]:
    """Keys of the runs a resume skips: all, or all but those whose last row is an infrastructure error."""
    return {result_key(r) for r in latest_per_run(results) if not (retry_errors and is_infrastructure_error(r))}
