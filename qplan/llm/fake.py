"""A scripted model for tests and benchmarks: ``fake/<name>``.

Tests ``enqueue()`` replies (text, an exception to raise, or a function of the messages)
and read ``history`` — the messages of every request the model received. It runs behind the
same client path (cache, call log, retries) as every other model, so the real client is used.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field

from qplan.core.errors import LLMError

Reply = str | BaseException | Callable[[list[dict]], str]


@dataclass
class Request:
    messages: list[dict]
    params: dict
    metadata: dict


@dataclass
class ScriptedModel:
    name: str
    latency_s: float = 0.0
    default: Reply | None = None  # answer when the queue is empty (None: that is an error)
    context_tokens: int | None = None  # its context window (prompt words count as tokens)
    queue: deque = field(default_factory=deque)
    history: list[Request] = field(default_factory=list)
    lock: threading.Lock = field(default_factory=threading.Lock)

    def enqueue(self, *replies: Reply) -> ScriptedModel:
        with self.lock:
            self.queue.extend(replies)
        return self

    @property
    def prompts(self) -> list[str]:
        """The last message's text of every request, in order."""
        return [r.messages[-1]["content"] if r.messages else "" for r in self.history]

    def answer(self, messages: list[dict], params: dict, metadata: dict) -> str:
        with self.lock:
            self.history.append(Request(messages, params, metadata))
            reply = self.queue.popleft() if self.queue else self.default
        if self.latency_s:
            time.sleep(self.latency_s)
        if self.context_tokens is not None:
            used = sum(len(str(m.get("content", "")).split()) for m in messages)
            if used > self.context_tokens:
                # What a real server answers to an overlong request.
                raise LLMError(f"fake model {self.name}: prompt of {used} tokens exceeds the context window "
                               f"of {self.context_tokens}")
        if reply is None:
            raise LLMError(f"fake model {self.name} has no reply queued")
        if isinstance(reply, BaseException):
            raise reply
        if not callable(reply):
            return reply
        try:
            return reply(messages)
        except Exception as exc:
            # A broken reply function is a bug in the test, not a transient error to retry.
            raise LLMError(f"fake model {self.name}: reply function failed: {exc!r}") from exc


_models: dict[str, ScriptedModel] = {}
_models_lock = threading.Lock()


def scripted(name: str) -> ScriptedModel:
    """The scripted model answering to ``fake/<name>`` (created on first use)."""
    with _models_lock:
        if name not in _models:
            _models[name] = ScriptedModel(name)
        return _models[name]


def reset() -> None:
    with _models_lock:
        _models.clear()
