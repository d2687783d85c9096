"""Which model errors are worth retrying, and the tenacity policy that retries them."""

from __future__ import annotations

import logging
import time
from collections.abc import Callable

from tenacity import (
    RetryCallState,
    Retrying,
    retry_if_exception,
    stop_after_attempt,
    wait_exponential_jitter,
)

from qplan.core.errors import QplanError

log = logging.getLogger("qplan.llm")

RETRYABLE_NAMES = {"RateLimitError", "Timeout", "APITimeoutError", "APIConnectionError", "InternalServerError",
                   "ServiceUnavailableError", "BadGatewayError"}
FINAL_NAMES = {"AuthenticationError", "BadRequestError", "NotFoundError", "PermissionDeniedError",
               "ContextWindowExceededError", "UnprocessableEntityError", "ContentPolicyViolationError",
               "UnsupportedParamsError", "PaymentRequiredError"}
# Of the final errors, those that mean the request or its credentials are wrong (exit 2).
AUTH_NAMES = {"AuthenticationError", "PermissionDeniedError", "NotFoundError", "BadRequestError"}


def error_names(exc: BaseException) -> set[str]:
    return {cls.__name__ for cls in type(exc).__mro__}


def own_error(exc: BaseException) -> QplanError | None:
    """A qplan error raised inside a provider handler (litellm wraps those in its own types)."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, QplanError):
            return exc
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return None


def looks_like_auth(exc: BaseException) -> bool:
    """Some providers report missing credentials as a server error; retrying cannot fix that."""
    text = str(exc).lower()
    return "missing credentials" in text or "api key not" in text or "no api key" in text


def is_auth_error(exc: BaseException) -> bool:
    return bool(error_names(exc) & AUTH_NAMES) or looks_like_auth(exc)


def is_retryable(exc: BaseException) -> bool:
    from qplan.llm.context import looks_like_overflow

    # An overflowing request fails the same way every time, whatever the error type says.
    if own_error(exc) is not None or looks_like_auth(exc) or looks_like_overflow(str(exc)):
        return False
    names = error_names(exc)
    if names & FINAL_NAMES:
        return False
    if names & RETRYABLE_NAMES:
        return True
    status = getattr(exc, "status_code", None)
    return isinstance(status, int) and status >= 500


def retrying(attempts: int, max_wait_s: float, sleep: Callable[[float], None] = time.sleep,
             model: str = "") -> Retrying:
    def before_sleep(state: RetryCallState) -> None:
        exc = state.outcome.exception() if state.outcome else None
        wait = state.next_action.sleep if state.next_action else 0.0
        log.warning("model %s: %s, retry %d of %d in %.1f s", model, type(exc).__name__,
                    state.attempt_number, attempts - 1, wait)

    return Retrying(
        stop=stop_after_attempt(max(1, attempts)),
        wait=wait_exponential_jitter(initial=1.0, max=max_wait_s, jitter=1.0),
        retry=retry_if_exception(is_retryable),
        before_sleep=before_sleep,
        sleep=sleep,
        reraise=True,
    )
