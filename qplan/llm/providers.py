"""qplan's own providers: ``fake/`` (scripted), ``replay/`` and ``planbench/`` (recorded),
and ``local/``.

The client calls them directly (``own_provider``), behind the same cache, call log, retries
and concurrency limit as any hosted model: importing litellm costs seconds of CPU in every
process, and a replay or an offline run has no use for it. They are also registered in
``litellm.custom_provider_map``, so ``litellm.completion("fake/...")`` answers the same way.
"""

from __future__ import annotations

import os

_registered = False


def _response(litellm, model: str, text: str, prompt_tokens: int, completion_tokens: int):
    from litellm.types.utils import ModelResponse, Usage

    response = ModelResponse()
    response.model = model
    response.choices[0].message.content = text
    response.usage = Usage(prompt_tokens=prompt_tokens, completion_tokens=completion_tokens,
                           total_tokens=prompt_tokens + completion_tokens)
    return response


def _words(messages: list[dict]) -> int:
    return sum(len(str(m.get("content", "")).split()) for m in messages)


def guarded(provider: str, produce):
    """Run a provider's handler; a bug or a malformed reply in it is final, not a transient error.

    litellm wraps whatever a custom handler raises in a retryable error with the traceback in
    its text; an LLMError raised here is recognised as qplan's own and ends the call at once.
    """
    from qplan.core.errors import LLMError, QplanError

    try:
        text, prompt_tokens, completion_tokens = produce()
    except QplanError:
        raise
    except Exception as exc:
        if type(exc).__module__.split(".")[0] in ("litellm", "openai", "httpx"):
            raise  # an API error (a scripted model raising one, say): retried or not by its kind
        # Keep the message, not a traceback some providers append to it.
        detail = " ".join(str(exc).split("Traceback (most recent call last)")[0].split())[:160]
        raise LLMError(f"the {provider} model failed: {type(exc).__name__}: {detail}") from None
    if not isinstance(text, str):
        raise LLMError(f"the {provider} model returned {type(text).__name__}, not text")
    return text, prompt_tokens, completion_tokens


def _fake(model: str, messages: list[dict], params: dict, metadata: dict) -> tuple[str, int, int]:
    from qplan.llm.fake import scripted

    text = scripted(model).answer(messages, params, metadata)
    return text, _words(messages), len(str(text).split())


def _recorded(model: str, messages: list[dict], params: dict, metadata: dict) -> tuple[str, int, int]:
    from qplan.llm.recorded import answer

    text = answer(model, metadata)
    return text, _words(messages), len(str(text).split())


def _planbench(model: str, messages: list[dict], params: dict, metadata: dict) -> tuple[str, int, int]:
    from qplan.llm.planbench_runs import answer

    text = answer(model, metadata)
    return text, _words(messages), len(str(text).split())


def _local(model: str, messages: list[dict], params: dict, metadata: dict) -> tuple[str, int, int]:
    from qplan.llm.local import local_model

    return local_model(model).complete(messages, float(params.get("temperature", 0.7)), params.get("max_tokens"),
                                       params.get("stop"), params.get("seed"))


# provider prefix -> function (model, messages, params, metadata) -> (text, prompt tokens, completion tokens)
ANSWERERS = {"fake": _fake, "replay": _recorded, "planbench": _planbench, "local": _local}


def own_provider(model: str):
    """How qplan's own provider answers ``model`` — a function (messages, params, metadata) ->
    (text, prompt tokens, completion tokens) — or None when litellm routes it.

    ``params`` holds the request's parameters that are set, as litellm hands them to a handler."""
    prefix, slash, name = model.partition("/")
    answer = ANSWERERS.get(prefix) if slash else None
    if answer is None:
        return None
    return lambda messages, params, metadata: guarded(prefix, lambda: answer(name, messages, params, metadata))


def register(litellm) -> None:
    global _registered
    if _registered:
        return

    class Handler(litellm.CustomLLM):
        """One litellm handler per qplan provider; litellm calls ``completion`` with its whole
        argument list, of which qplan needs the model, messages, parameters and metadata."""

        def __init__(self, provider: str):
            super().__init__()
            self.provider = provider

        def completion(self, model, messages, api_base, custom_prompt_dict, model_response, print_verbose,
                       encoding, api_key, logging_obj, optional_params, acompletion=None, litellm_params=None,
                       logger_fn=None, headers=None, timeout=None, client=None):
            metadata = dict((litellm_params or {}).get("metadata") or {})
            # litellm hands over the model without its provider prefix.
            answer = own_provider(f"{self.provider}/{model}")
            text, prompt_tokens, completion_tokens = answer(messages, dict(optional_params), metadata)
            return _response(litellm, model, text, prompt_tokens, completion_tokens)

    litellm.custom_provider_map = [
        *[p for p in litellm.custom_provider_map if p.get("provider") not in ANSWERERS],
        *[{"provider": name, "custom_handler": Handler(name)} for name in ANSWERERS],
    ]
    litellm.utils.custom_llm_setup()
    _registered = True


def import_litellm():
    """Import litellm offline-safe: with its bundled price map, quiet, with qplan's providers."""
    # Without this, import litellm tries to fetch the price map over the network.
    os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
    import litellm

    litellm.suppress_debug_info = True
    register(litellm)
    return litellm
