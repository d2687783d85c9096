"""The one way to call a model: cache, concurrency limit, retries, usage, cost and log.

Model strings are litellm's (``openai/gpt-4o``, ``anthropic/...``, ``ollama/...``,
``openai/<name>`` with ``api_base`` for any OpenAI-compatible server) plus qplan's own
providers: ``local/gemma3-270m`` or ``local/<file.gguf>``, ``fake/<name>`` (scripted, for
tests) and ``replay/<transcripts.jsonl>`` (recorded replies).
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
import threading
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass

from pydantic import BaseModel

from qplan.core.errors import (
    CacheMissError,
    ContextExhaustedError,
    DeadlineExceeded,
    LLMAuthError,
    LLMError,
    UsageError,
)
from qplan.llm import rate_limits as limits
from qplan.llm.context import looks_like_overflow
from qplan.llm.providers import import_litellm, own_provider
from qplan.llm.retry import is_auth_error, looks_like_auth, own_error, retrying
from qplan.llm.secrets import redact, remember_url
from qplan.llm.store import CachedReply, Store

CACHE_MODES = ("on", "off", "only")
# Sent to an OpenAI-compatible server given with --api-base when no key is: llama.cpp's and
# vLLM's servers accept any key, but the OpenAI client refuses to send a request without one.
PLACEHOLDER_KEY = "no-key"
API_KEY_ENV = "QPLAN_API_KEY"

_limit_lock = threading.Lock()
_limit = threading.BoundedSemaphore(int(os.environ.get("QPLAN_LLM_CONCURRENCY", "8")))


def set_concurrency(limit: int) -> None:
    """How many model requests may be in flight at once in this process (all threads)."""
    global _limit
    with _limit_lock:
        _limit = threading.BoundedSemaphore(max(1, limit))


def concurrency_limit() -> threading.BoundedSemaphore:
    return _limit


class Completion(BaseModel):
    text: str
    model: str
    prompt_tokens: int
    completion_tokens: int
    cost_usd: float | None
    latency_s: float
    cached: bool
    cache_key: str
    sample_index: int = 0
    attempts: int = 1


@dataclass
class LLMSettings:
    cache: str = "on"
    attempts: int = 4
    timeout_s: float = 120.0
    max_wait_s: float = 30.0
    api_base: str | None = None
    deadline: float | None = None  # time.monotonic() past which no call starts or waits (--deadline)
    api_key: str | None = None  # never part of a cache key, log row or trace
    context_tokens: int | None = None  # overrides the model's own context window


def resolve_api_key(explicit: str | None, api_base: str | None) -> str | None:
    """--api-key, else $QPLAN_API_KEY, else a placeholder when --api-base names a server.

    None leaves litellm to read the provider's own variable (OPENAI_API_KEY, ...)."""
    key = explicit or os.environ.get(API_KEY_ENV) or None
    if key:
        from qplan.llm.secrets import remember

        remember(key)
        return key
    if api_base and not any(os.environ.get(name) for name in ("OPENAI_API_KEY", "HOSTED_VLLM_API_KEY")):
        return PLACEHOLDER_KEY
    return None


# Providers whose key litellm reads from one of these variables; a call to one of them with
# none set (and no --api-key, QPLAN_API_KEY or --api-base) cannot succeed.
PROVIDER_KEYS = {
    "openai": ("OPENAI_API_KEY",), "anthropic": ("ANTHROPIC_API_KEY",), "gemini": ("GEMINI_API_KEY", "GOOGLE_API_KEY"),
    "groq": ("GROQ_API_KEY",), "mistral": ("MISTRAL_API_KEY",), "deepseek": ("DEEPSEEK_API_KEY",),
    "xai": ("XAI_API_KEY",), "openrouter": ("OPENROUTER_API_KEY",), "cohere": ("COHERE_API_KEY", "CO_API_KEY"),
    "together_ai": ("TOGETHERAI_API_KEY", "TOGETHER_API_KEY"),
}


def missing_key(model: str, explicit: str | None, api_base: str | None) -> str | None:
    """Why a call to ``model`` cannot be authenticated, or None when it may be."""
    provider = model.split("/", 1)[0] if "/" in model else ""
    names = PROVIDER_KEYS.get(provider)
    if not names or explicit or api_base or os.environ.get(API_KEY_ENV) or any(os.environ.get(n) for n in names):
        return None
    return (f"model {model}: missing credentials: pass --api-key, set {API_KEY_ENV} or {' or '.join(names)}"
            " (replies already in the cache need none)")


def cache_key(model: str, messages: list[dict], params: dict, sample_index: int) -> str:
    """SHA-256 over everything that changes a reply (never Python's per-process ``hash``)."""
    payload = json.dumps({"model": model, "messages": messages, "params": params, "sample": sample_index},
                         sort_keys=True, separators=(",", ":"), ensure_ascii=False)
    return hashlib.sha256(payload.encode()).hexdigest()


def price(model: str, prompt_tokens: int, completion_tokens: int) -> float | None:
    """Cost in USD from litellm's price map, or None when it does not know the model."""
    provider = model.split("/", 1)[0]
    if provider in ("replay", "planbench", "local"):
        return None
    if provider == "fake" and "litellm" not in sys.modules:
        return None  # a scripted model has a price only if a test put one in litellm's map
    litellm = import_litellm()
    try:
        prompt_cost, completion_cost = litellm.cost_per_token(
            model=model, prompt_tokens=prompt_tokens, completion_tokens=completion_tokens)
    except Exception:
        return None
    return float(prompt_cost + completion_cost)


def check_model_string(litellm, model: str) -> None:
    """Refuse a model string litellm cannot route, before any request or retry."""
    try:
        litellm.get_llm_provider(model)
    except Exception:
        raise UsageError(
            f"cannot tell the provider of model {model!r}: use a litellm model string such as openai/gpt-4o, "
            "anthropic/claude-3-5-sonnet-latest, ollama/llama3, openai/<name> with --api-base, or local/gemma3-270m"
        ) from None


class LLMClient:
    """One client per run: it numbers repeated samples and calls so reruns replay exactly."""

    def __init__(self, settings: LLMSettings | None = None, store: Store | None = None,
                 run_id: str | None = None, sleep: Callable[[float], None] = time.sleep):
        self.settings = settings or LLMSettings()
        if self.settings.cache not in CACHE_MODES:
            raise UsageError(f"unknown cache mode {self.settings.cache!r}; choose from {', '.join(CACHE_MODES)}")
        self.store = store or Store()
        self.run_id = run_id
        self._sleep = sleep
        self._samples: Counter[str] = Counter()
        self._calls_per_problem: Counter[str] = Counter()
        self._lock = threading.Lock()
        self._windows: dict[str, int | None] = {}
        remember_url(self.settings.api_base)
        self._key_checked: set[str] = set()

    def context_window(self, model: str) -> int | None:
        if self.settings.context_tokens:
            return self.settings.context_tokens
        if model not in self._windows:
            from qplan.llm.context import context_window

            self._windows[model] = context_window(model)
        return self._windows[model]

    def fit(self, messages: list[dict[str, str]], model: str, max_tokens: int | None = None) -> list[dict[str, str]]:
        """``messages`` as they fit the model's context window with room for the reply: the
        oldest turns after the task left out if needed (see qplan.llm.context). Raises
        ContextExhaustedError when even the trimmed request is too long."""
        self._check_key(model)
        window = self.context_window(model)
        if not window:
            return messages
        from qplan.llm.context import DEFAULT_REPLY_TOKENS, fit, token_counter

        return fit(messages, window, max_tokens or DEFAULT_REPLY_TOKENS, token_counter(model), model)

    def _check_key(self, model: str) -> None:
        """Fail at once, before litellm is imported (seconds), when ``model`` needs a key none
        was given and no reply of it is cached (so no request can be answered without one)."""
        if self.settings.cache == "only" or model in self._key_checked:
            return
        missing = missing_key(model, self.settings.api_key, self.settings.api_base)
        holds = getattr(self.store, "holds_model", None)  # stores elsewhere (a Ray actor) may not say
        if missing and holds is not None and not (self.settings.cache == "on" and holds(model)):
            raise LLMAuthError(missing)
        self._key_checked.add(model)

    def complete(self, messages: list[dict[str, str]], model: str, *, temperature: float = 0.7,
                 seed: int | None = None, max_tokens: int | None = None, stop: list[str] | None = None,
                 metadata: dict[str, object] | None = None) -> Completion:
        # The cache key and the call log see the server without its credentials, so a trace
        # (which stores the redacted address) reruns from the same cache rows.
        params = {"temperature": temperature, "seed": seed, "max_tokens": max_tokens, "stop": stop,
                  "api_base": redact(self.settings.api_base) if self.settings.api_base else None}
        base = cache_key(model, messages, params, 0)
        metadata = dict(metadata or {})
        with self._lock:
            # Identical requests sampled at temperature > 0 are distinct samples, numbered in order.
            sample = self._samples[base] if temperature > 0 else 0
            self._samples[base] += 1
            problem = str(metadata.get("problem", ""))
            metadata["call_index"] = self._calls_per_problem[problem]
            self._calls_per_problem[problem] += 1
        key = cache_key(model, messages, params, sample)

        if self.settings.cache in ("on", "only"):
            hit = self.store.get(key)
            if hit is not None:
                done = Completion(text=hit.text, model=model, prompt_tokens=hit.prompt_tokens,
                                  completion_tokens=hit.completion_tokens, cost_usd=hit.cost_usd, latency_s=0.0,
                                  cached=True, cache_key=key, sample_index=sample, attempts=0)
                self._log(done, messages, params, None)
                return done
            if self.settings.cache == "only":
                error = CacheMissError(f"cache only: no cached reply from {model} for this request "
                                       f"(key {key[:12]}); rerun with --cache on to call the model")
                self._log_failure(model, messages, params, key, str(error), 0)
                raise error

        done = self._call(model, messages, params, key, sample, metadata)
        if self.settings.cache == "on":
            self.store.put(key, model, CachedReply(done.text, done.prompt_tokens, done.completion_tokens, done.cost_usd))
        self._log(done, messages, params, None)
        return done

    def _call(self, model: str, messages: list[dict], params: dict, key: str, sample: int,
              metadata: dict) -> Completion:
        missing = missing_key(model, self.settings.api_key, self.settings.api_base)
        if missing:  # known before importing litellm (seconds) and sending anything
            self._log_failure(model, messages, params, key, missing, 0)
            raise LLMAuthError(missing)
        set_params = {"temperature": params["temperature"],
                      **{name: params[name] for name in ("seed", "max_tokens", "stop") if params[name] is not None}}
        self._time_left()  # past the run's deadline no call starts
        own = own_provider(model)
        if own is None:
            litellm = import_litellm()
            check_model_string(litellm, model)
            kwargs: dict[str, object] = {"model": model, "messages": messages, "num_retries": 0,
                                         "metadata": metadata, **set_params}
            if self.settings.api_base:
                kwargs["api_base"] = self.settings.api_base
            api_key = resolve_api_key(self.settings.api_key, self.settings.api_base)
            if api_key:
                kwargs["api_key"] = api_key

            def prepare() -> None:
                kwargs["timeout"] = self._time_left()  # each attempt gets what is left of the deadline

            def answer() -> tuple[str, int, int]:
                response = litellm.completion(**kwargs)
                usage = getattr(response, "usage", None)
                return (response.choices[0].message.content or "", int(getattr(usage, "prompt_tokens", 0) or 0),
                        int(getattr(usage, "completion_tokens", 0) or 0))
        else:
            def prepare() -> None:
                self._time_left()  # nor does a retry

            def answer() -> tuple[str, int, int]:
                return own(messages, dict(set_params), dict(metadata))
        attempts = 0
        started = time.perf_counter()

        def send():
            nonlocal started
            prepare()
            with concurrency_limit():
                started = time.perf_counter()
                return answer()

        estimate = limits.estimate_tokens(messages, params["max_tokens"])
        try:
            for attempt in retrying(self.settings.attempts, self.settings.max_wait_s, self._wait, model):
                with attempt:
                    attempts += 1
                    # The bench's per-provider limits, if any; a 429 there waits without spending an attempt.
                    response = limits.call(model, estimate, send, self._sleep, limits.tokens_used)
        except Exception as exc:
            message = self._describe(model, exc, attempts)
            self._log_failure(model, messages, params, key, message, attempts)
            inner = own_error(exc)
            names = {cls.__name__ for cls in type(exc).__mro__}
            overflow = "ContextWindowExceededError" in names or looks_like_overflow(str(inner or exc))
            if isinstance(inner, ContextExhaustedError) or (overflow and (inner is None or type(inner) is LLMError)):
                raise ContextExhaustedError(message) from None
            if inner is not None:
                raise inner from None
            raise (LLMAuthError if is_auth_error(exc) else LLMError)(message) from None
        latency = time.perf_counter() - started
        text, prompt_tokens, completion_tokens = response
        # A key echoed in a reply must not reach the trace, the cache or the log.
        text = redact(text)
        return Completion(text=text, model=model, prompt_tokens=prompt_tokens, completion_tokens=completion_tokens,
                          cost_usd=price(model, prompt_tokens, completion_tokens), latency_s=latency,
                          cached=False, cache_key=key, sample_index=sample, attempts=attempts)

    def _time_left(self) -> float:
        """The per-call timeout, cut to what the run's deadline leaves; past it, the run ends."""
        if self.settings.deadline is None:
            return self.settings.timeout_s
        left = self.settings.deadline - time.monotonic()
        if left <= 0:
            raise DeadlineExceeded("the run passed its --deadline while waiting for the model")
        return min(self.settings.timeout_s, left)

    def _wait(self, seconds: float) -> None:
        if self.settings.deadline is not None and time.monotonic() + seconds >= self.settings.deadline:
            raise DeadlineExceeded("the run passed its --deadline while waiting to retry a model call")
        self._sleep(seconds)

    @staticmethod
    def _describe(model: str, exc: BaseException, attempts: int) -> str:
        inner = own_error(exc)
        if inner is not None:
            return redact(str(inner))
        # Providers sometimes put a whole traceback in the message: keep the text before it.
        text = " ".join(str(exc).split("Traceback (most recent call last)")[0].split())
        name = type(exc).__name__
        for prefix in ("litellm.", f"{name}: ", "litellm.", f"{name}: "):
            text = text.removeprefix(prefix)
        tries = f" after {attempts} attempts" if attempts > 1 else ""
        if looks_like_auth(exc):
            # Providers report this as a server error; say what it is and how to fix it.
            return redact(f"model {model}: missing credentials: pass --api-key, set {API_KEY_ENV} or the "
                          f"provider's key variable (e.g. OPENAI_API_KEY) ({text[:160]})")
        return redact(f"model {model} failed{tries}: {type(exc).__name__}: {text[:300]}")

    def _log(self, done: Completion, messages: list, params: dict, error: str | None) -> None:
        self.store.log_call(run_id=self.run_id, model=done.model, params=params, messages=messages,
                            response=done.text, prompt_tokens=done.prompt_tokens,
                            completion_tokens=done.completion_tokens,
                            cost_usd=(0.0 if done.cost_usd is not None else None) if done.cached else done.cost_usd,
                            latency_s=done.latency_s, cached=done.cached, cache_key=done.cache_key, error=error,
                            attempts=done.attempts)

    def _log_failure(self, model: str, messages: list, params: dict, key: str, error: str, attempts: int) -> None:
        self.store.log_call(run_id=self.run_id, model=model, params=params, messages=messages, response=None,
                            prompt_tokens=0, completion_tokens=0, cost_usd=None, latency_s=0.0, cached=False,
                            cache_key=key, error=error, attempts=attempts)
