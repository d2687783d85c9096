"""A recorded model, ``planbench/<results.json>``, answering from a PlanBench results file.

PlanBench's results files hold one row per problem (``instance_id``): an I/O run's reply in
``llm_raw_response``, a back-prompting run's whole conversation in ``messages``. The n-th call
made while solving ``.../instance-N.pddl`` gets row N's n-th reply (an I/O row has one). A
back-prompting row that PlanBench ended with ``context_window_hit`` answers the call after its
last reply as the API did then: with a context-window error.
"""

from __future__ import annotations

import json
import re
import threading
from pathlib import Path

from qplan.core.errors import ContextExhaustedError, TranscriptError

_files: dict[str, dict[int, tuple[list[str], bool]]] = {}
_lock = threading.Lock()
_INSTANCE = re.compile(r"instance-(\d+)\.pddl$")


def replies_of(row: dict) -> list[str]:
    """The model's replies recorded in one row, in order."""
    if isinstance(row.get("messages"), list):
        return [str(m.get("content") or "") for m in row["messages"]
                if isinstance(m, dict) and m.get("role") == "assistant"]
    reply = row.get("llm_raw_response")
    return [reply] if isinstance(reply, str) else []


def read_results(path: Path) -> dict:
    """The parsed file, checked to be a PlanBench results file."""
    if not path.is_file():
        raise TranscriptError(f"PlanBench results file not found: {path}")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise TranscriptError(f"cannot read {path} as JSON: {type(exc).__name__}") from None
    rows = data.get("instances") if isinstance(data, dict) else None
    if not isinstance(rows, list) or not all(isinstance(r, dict) and "instance_id" in r for r in rows):
        raise TranscriptError(f"{path} is not a PlanBench results file (needs 'instances' rows with 'instance_id')")
    return data


def load(path: str) -> dict[int, tuple[list[str], bool]]:
    with _lock:
        if path not in _files:
            rows = read_results(Path(path))["instances"]
            table: dict[int, tuple[list[str], bool]] = {}
            for row in rows:
                try:
                    table[int(row["instance_id"])] = (replies_of(row), bool(row.get("context_window_hit")))
                except (TypeError, ValueError):
                    raise TranscriptError(f"{path}: instance_id {row['instance_id']!r} is not a number") from None
            _files[path] = table
        return _files[path]


def answer(path: str, metadata: dict) -> str:
    problem = str(metadata.get("problem", ""))
    index = int(metadata.get("call_index", 0))
    match = _INSTANCE.search(problem)
    if not match:
        raise TranscriptError(f"PlanBench results answer instance-N.pddl problems, not {problem or '(none given)'}")
    recorded = load(path).get(int(match.group(1)))
    if recorded is None:
        raise TranscriptError(f"{path} has no run of instance {match.group(1)}")
    replies, context_hit = recorded
    if index == len(replies) and context_hit:
        raise ContextExhaustedError(f"the recorded run of instance {match.group(1)} hit the model's context window here")
    if index >= len(replies):
        raise TranscriptError(f"{path}: instance {match.group(1)} has {len(replies)} recorded replies, "
                              f"call {index + 1} asked for one more")
    return replies[index]
