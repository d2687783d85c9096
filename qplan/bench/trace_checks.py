"""A trace read back from disk is input like any other: check it before trusting it.

A trace names the files it was run on, so a tampered one could point ``replay --rerun`` at any
file; the file must look like a problem (or domain) before it is parsed, and a failure never
shows the file's contents. Counts and ids must be consistent with the trace itself.
"""

from __future__ import annotations

import re
from pathlib import Path

from qplan.core.errors import InputFileError, QplanError
from qplan.core.records import QueryEvent, Trace

_COMMENT = re.compile(r";[^\n]*")


def _bad(path: Path | str, what: str) -> InputFileError:
    return InputFileError(f"trace {path}: {what}")


def check_trace(trace: Trace, source: Path | str) -> None:
    """Ids in range, counts that never go down, and run settings of the right types."""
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
    config = trace.config
    if not config:
        return
    checks = {
        "budget": lambda v: v is None or (isinstance(v, int) and not isinstance(v, bool) and v >= 0),
        "seed": lambda v: isinstance(v, int) and not isinstance(v, bool),
        "max_steps": lambda v: isinstance(v, int) and not isinstance(v, bool) and v >= 1,
        "accounting": lambda v: v in ("unique", "strict"),
        "planner": lambda v: isinstance(v, str) and bool(v),
        "model": lambda v: v is None or isinstance(v, str),
        "problem_path": lambda v: isinstance(v, str) and bool(v),
        "domain_path": lambda v: v is None or isinstance(v, str),
        "api_base": lambda v: v is None or isinstance(v, str),
        "planner_options": lambda v: v is None or isinstance(v, dict),
        "timeout_s": lambda v: v is None or (isinstance(v, int | float) and not isinstance(v, bool) and v > 0),
        "deadline_s": lambda v: v is None or (isinstance(v, int | float) and not isinstance(v, bool) and v > 0),
        "plan": lambda v: v is None or (isinstance(v, list) and all(isinstance(a, str) for a in v)),
    }
    for name, ok in checks.items():
        if name in config and not ok(config[name]):
            raise _bad(source, f"config.{name} has a value of the wrong type or range")
    for name in ("problem_path", "planner", "seed"):
        if name not in config:
            raise _bad(source, f"config.{name} is missing")


def _head(path: Path) -> str:
    with path.open("rb") as handle:
        data = handle.read(65536)
    return _COMMENT.sub("", data.decode("utf-8", errors="replace")).lower()


def check_problem_file(path: str, domain: str | None, source: Path | str) -> None:
    """The trace's files must be a problem (PDDL or cooking task) and a domain, judged before parsing."""
    from qplan.domains.cooking.tasks import is_cooking_file

    p = Path(path)
    if not p.is_file():
        raise _bad(source, f"its problem file {path} does not exist")
    if p.suffix == ".json":
        if not is_cooking_file(p):
            raise _bad(source, f"its problem file {path} is not a cooking task; refusing to rerun")
    else:
        head = _head(p)
        if "(define" not in head or "(problem" not in head:
            raise _bad(source, f"its problem file {path} is not a PDDL problem; refusing to rerun")
    if domain is not None:
        d = Path(domain)
        if not d.is_file():
            raise _bad(source, f"its domain file {domain} does not exist")
        head = _head(d)
        if "(define" not in head or "(domain" not in head:
            raise _bad(source, f"its domain file {domain} is not a PDDL domain; refusing to rerun")


def load_checked(path: str, domain: str | None, source: Path | str, world: str = "auto"):
    """Load the trace's problem; a file that does not load is named, its contents never shown."""
    from qplan.domains.load import load_problem

    check_problem_file(path, domain, source)
    try:
        return load_problem(path, domain, world)
    except QplanError:
        raise _bad(source, f"its problem file {path} does not load as a problem") from None
