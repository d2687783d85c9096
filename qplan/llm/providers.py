"""qplan's own litellm providers: ``fake/``, ``replay/`` and ``local/``.

They are registered in ``litellm.custom_provider_map`` so their calls take the same path
through litellm, the cache and the call log as any hosted model.
"""

from __future__ import annotations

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
        text = produce()
    except QplanError:
        raise
    except Exception as exc:
        if type(exc).__module__.split(".")[0] in ("litellm", "openai", "httpx"):
            raise  # an API error (a scripted model raising one, say): retried or not by its kind
        detail = " ".join(str(exc).split())[:160]
        raise LLMError(f"the {provider} model failed: {type(exc).__name__}: {detail}") from None
    if not isinstance(text, str):
        raise LLMError(f"the {provider} model returned {type(text).__name__}, not text")
    return text


def register(litellm) -> None:
    global _registered
    if _registered:
        return

    class Fake(litellm.CustomLLM):
        def completion(self, model, messages, api_base, custom_prompt_dict, model_response, print_verbose,
                       encoding, api_key, logging_obj, optional_params, acompletion=None, litellm_params=None,
                       logger_fn=None, headers=None, timeout=None, client=None):
            from qplan.llm.fake import scripted

            metadata = dict((litellm_params or {}).get("metadata") or {})
            text = guarded("fake", lambda: scripted(model).answer(messages, dict(optional_params), metadata))
            return _response(litellm, model, text, _words(messages), len(text.split()))

    class Replay(litellm.CustomLLM):
        def completion(self, model, messages, api_base, custom_prompt_dict, model_response, print_verbose,
                       encoding, api_key, logging_obj, optional_params, acompletion=None, litellm_params=None,
                       logger_fn=None, headers=None, timeout=None, client=None):
            from qplan.llm.replay import answer

            metadata = dict((litellm_params or {}).get("metadata") or {})
            text = guarded("replay", lambda: answer(model, metadata))
            return _response(litellm, model, text, _words(messages), len(text.split()))

    class Local(litellm.CustomLLM):
        def completion(self, model, messages, api_base, custom_prompt_dict, model_response, print_verbose,
                       encoding, api_key, logging_obj, optional_params, acompletion=None, litellm_params=None,
                       logger_fn=None, headers=None, timeout=None, client=None):
            from qplan.llm.local import local_model

            params = dict(optional_params)
            reply = []
            text = guarded("local", lambda: reply.extend(local_model(model).complete(
                messages, float(params.get("temperature", 0.7)), params.get("max_tokens"),
                params.get("stop"), params.get("seed"))) or reply[0])
            _, prompt_tokens, completion_tokens = reply
            return _response(litellm, model, text, prompt_tokens, completion_tokens)

    litellm.custom_provider_map = [
        *[p for p in litellm.custom_provider_map if p.get("provider") not in ("fake", "replay", "local")],
        {"provider": "fake", "custom_handler": Fake()},
        {"provider": "replay", "custom_handler": Replay()},
        {"provider": "local", "custom_handler": Local()},
    ]
    litellm.utils.custom_llm_setup()
    _registered = True
