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

import threading

from qplan.core.errors import TranscriptError
from qplan.core.transcripts import read_rows

WITH_TRANSLATIONS = "responses_with_translations"
_tables: dict[str, dict[str, dict[str, list[str]]]] = {}
_lock = threading.Lock()


def load(path: str) -> dict[str, dict[str, list[str]]]:
    """The replies of each recorded problem, by problem (read once per process)."""
    with _lock:
        if path not in _tables:
            table: dict[str, dict[str, list[str]]] = {}
            for row in read_rows(path):
                table[str(row["problem"])] = {"responses": row["responses"]}
                interleaved = row.get(WITH_TRANSLATIONS)
                if isinstance(interleaved, list) and all(isinstance(r, str) for r in interleaved):
                    table[str(row["problem"])][WITH_TRANSLATIONS] = interleaved
            _tables[path] = table
        return _tables[path]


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
