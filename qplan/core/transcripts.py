"""Recorded-run transcripts (JSON lines): the one reader of the file, for every user of it.

Each line is one recorded run of one problem: ``problem`` (the problem file with its parent
folder, e.g. ``generated_basic_3/instance-5.pddl``), ``responses`` (the model's replies in
call order) and whatever the recording kept of its outcome (goal, edges, nodes, plan, calls).
The recorded model (``replay/<file>``), the recorded order of offered actions and the paper
replays all read the file through ``read_rows``, which parses it once per process.
"""

from __future__ import annotations

import json
import threading
from pathlib import Path

from qplan.core.actions import format_action, split_action
from qplan.core.errors import TranscriptError
from qplan.core.order import RecordedOrder

_rows: dict[str, list[dict]] = {}
_lock = threading.Lock()


def read_rows(path: str | Path) -> list[dict]:
    """Every line of a transcripts file, checked to hold a problem and its replies."""
    key = str(path)
    with _lock:
        if key not in _rows:
            _rows[key] = _read(Path(path))
        return _rows[key]


def _read(path: Path) -> list[dict]:
    if not path.is_file():
        raise TranscriptError(f"transcript file not found: {path}")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise TranscriptError(f"cannot read transcript {path}: {type(exc).__name__}") from None
    rows = []
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
            responses = row["responses"]
            row["problem"]
        except (ValueError, KeyError, TypeError):
            raise TranscriptError(f"{path}:{number}: not a transcript line (needs 'problem' and 'responses')") from None
        if not isinstance(responses, list) or not all(isinstance(r, str) for r in responses):
            raise TranscriptError(f"{path}:{number}: 'responses' must be a list of strings")
        rows.append(row)
    return rows


def canonical(action: str) -> str:
    name, args = split_action(action)
    return format_action(name, args)


def offered_orders(row: dict) -> list[list[str]]:
    """Every order of offered actions a recorded ToI run shows: the actions of its
    ``[Skip LLM]`` entries, and the valid actions its proposal prompts listed."""
    orders = []
    for call in row.get("calls") or []:
        if call.get("skip"):
            actions = call.get("actions") or []
        elif "PROPOSAL" in str(call.get("kind", "")) and "Valid Actions:" in str(call.get("prompt", "")):
            block = call["prompt"].split("Valid Actions:", 1)[1]
            actions = []
            for line in block.splitlines()[1:]:
                if not line.startswith("- "):
                    break
                actions.append(line[2:].strip())
        else:
            continue
        try:
            orders.append([canonical(a) for a in actions])
        except ValueError:
            continue  # a listing that is not actions tells nothing about the order
    return orders


def recorded_order(transcripts: str | Path, problem_key: str) -> RecordedOrder:
    """The offered-action orders the recorded run of ``problem_key`` used (none: all sorted)."""
    for row in read_rows(transcripts):
        if str(row.get("problem")) == problem_key:
            return RecordedOrder(offered_orders(row))
    raise TranscriptError(f"transcript {transcripts} has no run of problem {problem_key}")
