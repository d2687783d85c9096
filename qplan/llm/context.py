"""Keeping a conversation inside a model's context window.

A planner's conversation grows by one reply and one feedback message per decision. Once it
would overflow the model's context window, the oldest turns after the task statement are
left out, a pair (reply, feedback) at a time, and a one-line note says so; the system
message, the first user message (the task) and the newest turns always stay. When even that
does not fit, :class:`ContextExhaustedError` ends the run with status ``context_exhausted``:
sending it anyway would fail the same way every time, so it is never sent or retried.

The window comes from the model: llama.cpp's ``n_ctx`` for ``local/`` models, a scripted
model's ``context_tokens`` for ``fake/``, litellm's model table (``max_input_tokens``) for
hosted ones; :class:`~qplan.llm.client.LLMSettings` ``context_tokens`` overrides it (for an
OpenAI-compatible server litellm does not know). Unknown windows are not trimmed.
"""

from __future__ import annotations

import re
from collections.abc import Callable

from qplan.core.defaults import DEFAULT_MAX_STEPS
from qplan.core.errors import ContextExhaustedError

# Room kept for the reply when the request does not set max_tokens (the local model's default).
DEFAULT_REPLY_TOKENS = 256

# Planner options for the bundled-size local models: short replies and one format reminder
# keep a run of the README's example near a minute on two cores. Explicit options win.
LOCAL_DEFAULTS: dict[str, object] = {"max_tokens": 96, "format_retries": 1}
LOCAL_MAX_STEPS = 5

_OVERFLOW = re.compile(r"context (window|length)|maximum context|too many tokens|exceeds? .*context|"
                       r"prompt is too long|input is too long", re.IGNORECASE)


def looks_like_overflow(text: str) -> bool:
    """Provider messages that mean "the request is longer than the context window"."""
    return bool(_OVERFLOW.search(text))


def planner_defaults(model: str | None) -> dict[str, object]:
    """Option defaults a planner should use with ``model`` unless the user set them."""
    if model and model.split("/", 1)[0] == "local":
        return dict(LOCAL_DEFAULTS)
    return {}


def default_max_steps(model: str | None) -> int:
    """The decision limit when none is given: fewer for local/ models, whose calls take seconds."""
    return LOCAL_MAX_STEPS if model and model.split("/", 1)[0] == "local" else DEFAULT_MAX_STEPS


def context_window(model: str) -> int | None:
    """The model's context window in tokens, or None when it is not known."""
    prefix, _, name = model.partition("/")
    if prefix == "fake":
        from qplan.llm.fake import scripted

        return scripted(name).context_tokens
    if prefix == "local":
        from qplan.llm.local import local_model

        return local_model(name).n_ctx
    if prefix in ("replay", "planbench"):
        return None
    from qplan.llm.providers import import_litellm

    litellm = import_litellm()
    try:
        info = litellm.get_model_info(model)
    except Exception:
        return None
    window = info.get("max_input_tokens") or info.get("max_tokens")
    return int(window) if window else None


def token_counter(model: str) -> Callable[[list[dict]], int]:
    """How many prompt tokens ``model`` would count for a list of messages."""
    prefix, _, name = model.partition("/")
    if prefix in ("fake", "replay", "planbench"):
        # The scripted providers report words as tokens; count the same way.
        return lambda messages: sum(len(str(m.get("content", "")).split()) for m in messages)
    if prefix == "local":
        from qplan.llm.local import local_model

        return local_model(name).count_tokens
    from qplan.llm.providers import import_litellm

    litellm = import_litellm()

    def count(messages: list[dict]) -> int:
        try:
            return int(litellm.token_counter(model=model, messages=messages))
        except Exception:
            return sum(len(str(m.get("content", ""))) for m in messages) // 3 + 4 * len(messages)

    return count


def _note(left_out: int) -> str:
    return (f"\n\n({left_out} earlier messages of this conversation were left out to fit the model's "
            "context window; the newest ones follow.)")


def fit(messages: list[dict], window: int, reply_tokens: int, count: Callable[[list[dict]], int],
        model: str = "the model") -> list[dict]:
    """``messages`` trimmed to leave ``reply_tokens`` of ``window`` for the reply."""
    room = window - reply_tokens
    needed = count(messages)
    if needed <= room:
        return messages
    head_end = 0
    while head_end < len(messages) and messages[head_end].get("role") == "system":
        head_end += 1
    head_end = min(head_end + 1, len(messages))  # and the task statement
    head, rest = messages[:head_end], messages[head_end:]
    # Leave out the oldest turns two messages at a time (a reply and its feedback), so the
    # roles still alternate; the last message is the request itself and always stays.
    for drop in [*range(2, len(rest), 2), len(rest) - 1]:
        if drop <= 0:
            continue
        last = dict(head[-1])
        last["content"] = str(last.get("content", "")) + _note(drop)
        candidate = [*head[:-1], last, *rest[drop:]]
        needed = count(candidate)
        if needed <= room:
            return candidate
    raise ContextExhaustedError(
        f"the request to {model} needs {needed} prompt tokens but its context window of {window} leaves "
        f"{room} after {reply_tokens} for the reply, even with earlier turns left out")
