"""A recorded model, ``replay/<transcripts.jsonl>``, answering from someone else's run.

Each line holds ``problem`` (the problem file with its parent folder, e.g.
``generated_basic_3/instance-5.pddl``) and ``responses`` in order: the n-th call made while
solving that problem gets the n-th response. The client numbers calls per problem and passes
that number, with the problem, as request metadata.

A line may also hold ``responses_with_translations``: the same responses with the replies of
the state-translation calls the recorded run made interleaved in call order. It is served
instead when the request's metadata says the run renders states with the model
(``render=llm``).
"""

from __future__ import annotations

import json
import threading
from pathlib import Path

from qplan.core.errors import TranscriptError

_transcripts: dict[str, dict[str, dict[str, list[str]]]] = {}
WITH_TRANSLATIONS = "responses_with_translations"
_lock = threading.Lock()


def load(path: str) -> dict[str, dict[str, list[str]]]:
    with _lock:
        if path not in _transcripts:
            _transcripts[path] = _read(Path(path))
        return _transcripts[path]


def _read(path: Path) -> dict[str, dict[str, list[str]]]:
    if not path.is_file():
        raise TranscriptError(f"transcript file not found: {path}")
    table: dict[str, dict[str, list[str]]] = {}
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise TranscriptError(f"cannot read transcript {path}: {type(exc).__name__}") from None
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
            problem, responses = row["problem"], row["responses"]
        except (ValueError, KeyError, TypeError):
            raise TranscriptError(f"{path}:{number}: not a transcript line (needs 'problem' and 'responses')") from None
        if not isinstance(responses, list) or not all(isinstance(r, str) for r in responses):
            raise TranscriptError(f"{path}:{number}: 'responses' must be a list of strings")
        table[str(problem)] = {"responses": responses}
        interleaved = row.get(WITH_TRANSLATIONS)
        if isinstance(interleaved, list) and all(isinstance(r, str) for r in interleaved):
            table[str(problem)][WITH_TRANSLATIONS] = interleaved
    return table


def answer(path: str, metadata: dict) -> str:
    problem = str(metadata.get("problem", ""))
    index = int(metadata.get("call_index", 0))
    table = load(path)
    if problem not in table:
        raise TranscriptError(f"transcript {path} has no responses for problem {problem or '(none given)'}")
    lists = table[problem]
    kind = WITH_TRANSLATIONS if metadata.get("render") == "llm" and WITH_TRANSLATIONS in lists else "responses"
    responses = lists[kind]
    if index >= len(responses):
        raise TranscriptError(f"transcript exhausted: {problem} has {len(responses)} recorded responses, "
                              f"call {index + 1} asked for one more")
    return responses[index]
