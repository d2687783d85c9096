"""Trace files: one run's every event, as written to RUN_DIR/traces/ and by ``--trace``.

A trace read back from disk is input like any other: its ids and counts are checked against
the trace itself before anything trusts them.
"""

from __future__ import annotations

from pathlib import Path

from pydantic import ValidationError

from qplan.core.errors import InputFileError
from qplan.core.records import QueryEvent, Trace


def load_trace(path: str | Path) -> Trace:
    p = Path(path)
    if not p.is_file():
        raise InputFileError(f"trace file not found: {p}")
    text = p.read_text(errors="replace")
    try:
        trace = Trace.model_validate_json(p.read_bytes())
    except (ValidationError, ValueError) as exc:
        hint = _not_a_trace(text)
        if hint:
            raise InputFileError(f"{p} is {hint}, not a trace; traces are the files in RUN_DIR/traces/") from None
        raise InputFileError(f"cannot read trace {p}: {_reason(exc)}"[:300]) from None
    except OSError as exc:
        raise InputFileError(f"cannot read trace {p}: {exc.strerror}") from None
    check_trace(trace, p)
    return trace


def _not_a_trace(text: str) -> str | None:
    """What a JSON file handed to replay is, when it is a bench's other output."""
    import json

    try:
        data = json.loads(text)
    except ValueError:
        first = text.lstrip().splitlines()[0] if text.strip() else ""
        try:
            row = json.loads(first)
        except ValueError:
            return None
        return "a results file (one run result per line)" if isinstance(row, dict) and "wmq" in row else None
    if isinstance(data, dict) and "sessions" in data and "runs" in data:
        return "a bench manifest (run.json)"
    if isinstance(data, dict) and "wmq" in data and "events" not in data:
        return "a run result"
    if isinstance(data, dict) and "instances" in data and "task" in data:
        return "a PlanBench results file (prompts and model replies of PlanBench's own runs)"
    return None


def _reason(exc: Exception) -> str:
    """Why a file is not a trace, in words that quote none of its contents (a shared run
    folder is untrusted: its files may hold anything)."""
    if isinstance(exc, ValidationError):
        errors = exc.errors(include_input=False, include_url=False)
        if errors and errors[0]["type"] != "json_invalid":
            where = ".".join(str(part) for part in errors[0]["loc"]) or "the top level"
            return f"{where}: {errors[0]['msg']}"
    return ("it is not JSON (a plan or text file?); a trace is the JSON file qplan writes with --trace "
            "or into RUN_DIR/traces/")


def _bad(path: Path | str, what: str) -> InputFileError:
    return InputFileError(f"trace {path}: {what}")


def check_trace(trace: Trace, source: Path | str) -> None:
    """Ids in range and counts that never go down (the run settings are typed: see
    qplan.core.settings.RunConfig)."""
    n = len(trace.states)
    last = 0
    for index, event in enumerate(trace.events, start=1):
        if not isinstance(event, QueryEvent):
            continue
        ids = [event.query.state_id, event.response.next_state_id]
        if any(i is not None and not 0 <= i < n for i in ids):
            raise _bad(source, f"event {index} refers to a state that is not in the trace ({n} states)")
        if event.wmq_after < last:
            raise _bad(source, f"event {index}: the WMQ count goes down ({last} to {event.wmq_after})")
        last = event.wmq_after
