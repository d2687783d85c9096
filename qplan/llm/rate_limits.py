"""Per-provider limits on model calls, shared by every worker of a bench.

A bench may run many planners at once, in threads or on other machines, all calling the same
provider. The provider's own limits (requests and tokens per minute) and the user's wish
(calls in flight) apply to the sum of them, so one ``Ledger`` decides for everyone: in this
process (``LocalLimiter``) or in one Ray actor that all workers ask (qplan.bench.executors.ray_session).

A 429 from the provider pauses the whole provider for the time it asks (or a growing wait)
and the call is tried again: it does not count as one of the call's failed attempts, so a
busy provider slows a bench down but does not fail its runs.
"""

from __future__ import annotations

import itertools
import json
import threading
import time
from collections import deque
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

WINDOW_S = 60.0
POLL_S = 0.05  # how often a call waiting for a free slot asks again


@dataclass(frozen=True)
class Limits:
    concurrency: int | None = None  # calls in flight per provider
    rpm: int | None = None  # requests per minute per provider
    tpm: int | None = None  # tokens (prompt + completion) per minute per provider
    rate_limit_wait_s: float = 900.0  # total time one call may spend waiting out 429s
    lease_s: float = 600.0  # a slot held longer than this (its worker died) is given back

    @property
    def active(self) -> bool:
        return any(v is not None for v in (self.concurrency, self.rpm, self.tpm))


def provider_of(model: str) -> str:
    """``openai/gpt-4o`` -> ``openai``; litellm's bare names (``gpt-4o``) count as their own."""
    return model.split("/", 1)[0] if "/" in model else model


def estimate_tokens(messages: list[dict], max_tokens: int | None) -> int:
    """A cheap upper-ish guess made before the call (about 4 characters a token)."""
    chars = len(json.dumps(messages, ensure_ascii=False))
    return chars // 4 + (max_tokens if max_tokens is not None else 256)


@dataclass
class _Provider:
    in_flight: dict[int, float] = field(default_factory=dict)  # ticket -> lease expiry
    requests: deque = field(default_factory=deque)  # start times in the last window
    tokens: deque = field(default_factory=deque)  # (time, tokens) in the last window
    paused_until: float = 0.0
    pauses: int = 0


class Ledger:
    """The decisions, with the clock passed in: ``try_acquire`` never blocks."""

    def __init__(self, limits: Limits):
        self.limits = limits
        self._providers: dict[str, _Provider] = {}
        self._tickets = itertools.count(1)
        self._owner: dict[int, str] = {}
        self._lock = threading.Lock()

    def _get(self, provider: str, now: float) -> _Provider:
        p = self._providers.setdefault(provider, _Provider())
        while p.requests and p.requests[0] <= now - WINDOW_S:
            p.requests.popleft()
        while p.tokens and p.tokens[0][0] <= now - WINDOW_S:
            p.tokens.popleft()
        for ticket, expiry in list(p.in_flight.items()):
            if expiry <= now:
                del p.in_flight[ticket]
                self._owner.pop(ticket, None)
        return p

    def try_acquire(self, provider: str, tokens: int, now: float) -> tuple[int | None, float]:
        """``(ticket, 0)`` when the call may start now, else ``(None, seconds to wait)``."""
        lim = self.limits
        with self._lock:
            p = self._get(provider, now)
            waits = [p.paused_until - now]
            if lim.concurrency is not None and len(p.in_flight) >= lim.concurrency:
                waits.append(POLL_S)
            if lim.rpm is not None and len(p.requests) >= lim.rpm:
                waits.append(p.requests[len(p.requests) - lim.rpm] + WINDOW_S - now)
            if lim.tpm is not None and p.tokens:
                # A call larger than the whole budget still runs, alone, once the window is empty.
                need = min(tokens, lim.tpm)
                used = sum(t for _, t, _ in p.tokens)
                if used + need > lim.tpm:
                    for at, spent, _ in p.tokens:
                        used -= spent
                        if used + need <= lim.tpm:
                            waits.append(at + WINDOW_S - now)
                            break
            wait = max(waits)
            if wait > 0:
                return None, max(wait, 0.001)
            ticket = next(self._tickets)
            p.in_flight[ticket] = now + lim.lease_s
            self._owner[ticket] = provider
            p.requests.append(now)
            p.tokens.append((now, tokens, ticket))
            return ticket, 0.0

    def release(self, ticket: int, tokens_used: int | None, now: float) -> None:
        """The call ended; its tokens are corrected from the estimate to what it used."""
        with self._lock:
            provider = self._owner.pop(ticket, None)
            if provider is None:
                return
            p = self._get(provider, now)
            p.in_flight.pop(ticket, None)
            if tokens_used is None:
                return
            for i, (at, _, owner) in enumerate(p.tokens):
                if owner == ticket:
                    p.tokens[i] = (at, tokens_used, ticket)
                    break

    def backoff(self, provider: str, seconds: float, now: float) -> None:
        """The provider said 429: nobody starts a call to it for ``seconds``."""
        with self._lock:
            p = self._get(provider, now)
            p.paused_until = max(p.paused_until, now + seconds)
            p.pauses += 1

    def snapshot(self, now: float) -> dict[str, dict]:
        with self._lock:
            out = {}
            for name in list(self._providers):
                p = self._get(name, now)
                out[name] = {"in_flight": len(p.in_flight), "requests": len(p.requests),
                             "tokens": sum(t for _, t, _ in p.tokens), "pauses": p.pauses}
            return out


class LocalLimiter:
    """A ledger for the threads of this process; waits by sleeping."""

    def __init__(self, limits: Limits, clock: Callable[[], float] = time.monotonic):
        self.limits = limits
        self.ledger = Ledger(limits)
        self._clock = clock

    def try_acquire(self, provider: str, tokens: int) -> tuple[int | None, float]:
        return self.ledger.try_acquire(provider, tokens, self._clock())

    def release(self, ticket: int, tokens_used: int | None) -> None:
        self.ledger.release(ticket, tokens_used, self._clock())

    def backoff(self, provider: str, seconds: float) -> None:
        self.ledger.backoff(provider, seconds, self._clock())


_active: object | None = None  # a LocalLimiter or anything with the same three methods


@contextmanager
def installed(limiter) -> Iterator[None]:
    """Route this process's model calls through ``limiter`` (None: no limits) for a while."""
    global _active
    previous, _active = _active, limiter
    try:
        yield
    finally:
        _active = previous


def current():
    return _active


def is_rate_limit(exc: BaseException) -> bool:
    names = {cls.__name__ for cls in type(exc).__mro__}
    return "RateLimitError" in names or getattr(exc, "status_code", None) == 429


def retry_after(exc: BaseException) -> float | None:
    """The wait a 429 asks for, from its Retry-After header when the provider sent one."""
    response = getattr(exc, "response", None)
    headers = getattr(response, "headers", None) or {}
    try:
        value = headers.get("retry-after") or headers.get("Retry-After")
        return float(value) if value is not None else None
    except (TypeError, ValueError, AttributeError):
        return None


def tokens_used(response) -> int | None:
    usage = getattr(response, "usage", None)
    if usage is None:
        return None
    return int(getattr(usage, "prompt_tokens", 0) or 0) + int(getattr(usage, "completion_tokens", 0) or 0)


def call(model: str, tokens: int, send: Callable[[], object], sleep: Callable[[float], None] = time.sleep,
         used: Callable[[object], int | None] = lambda response: None):
    """``send()`` once the limits allow it; a 429 pauses the provider and sends again.

    Without an installed limiter this is just ``send()``. Waiting out 429s stops after the
    limits' ``rate_limit_wait_s``; the last 429 is then raised to the caller's own retries.
    """
    limiter = _active
    if limiter is None:
        return send()
    provider = provider_of(model)
    waited = 0.0
    pause = 1.0
    while True:
        while True:
            ticket, wait = limiter.try_acquire(provider, tokens)
            if ticket is not None:
                break
            sleep(min(wait, 1.0))
        try:
            response = send()
        except Exception as exc:
            limiter.release(ticket, None)
            if not is_rate_limit(exc) or waited >= limiter.limits.rate_limit_wait_s:
                raise
            wait = retry_after(exc) or pause
            pause = min(pause * 2, 60.0)
            limiter.backoff(provider, wait)
            waited += wait
            continue
        limiter.release(ticket, used(response))
        return response
