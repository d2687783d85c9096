"""Per-provider limits (qplan.llm.rate_limits): the ledger's decisions on a made-up clock, 429s
waited out without spending a call's attempts, and ``--concurrency`` in a local bench."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from qplan.cli.main import app
from qplan.core.errors import LLMError
from qplan.llm import rate_limits as limits
from qplan.llm.client import LLMClient, LLMSettings
from qplan.llm.fake import scripted
from qplan.llm.rate_limits import Ledger, Limits, LocalLimiter
from qplan.llm.store import Store
from tests.bench_helpers import plan_reply, problem_folder
from tests.test_llm_client import MSG, Sleeps, litellm_error


def test_concurrency_is_per_provider_and_a_release_frees_the_slot():
    ledger = Ledger(Limits(concurrency=1))
    first, wait = ledger.try_acquire("openai", 10, now=0.0)
    assert first is not None and wait == 0
    blocked, wait = ledger.try_acquire("openai", 10, now=0.1)
    assert blocked is None and wait > 0
    other, _ = ledger.try_acquire("anthropic", 10, now=0.1)
    assert other is not None  # another provider has its own slot
    ledger.release(first, 12, now=0.2)
    again, _ = ledger.try_acquire("openai", 10, now=0.2)
    assert again is not None


def test_requests_per_minute_wait_for_the_oldest_to_leave_the_window():
    ledger = Ledger(Limits(rpm=2))
    for t in (0.0, 1.0):
        ticket, _ = ledger.try_acquire("p", 1, now=t)
        ledger.release(ticket, 1, now=t)
    ticket, wait = ledger.try_acquire("p", 1, now=2.0)
    assert ticket is None and wait == pytest.approx(58.0)
    ticket, _ = ledger.try_acquire("p", 1, now=60.01)
    assert ticket is not None


def test_tokens_per_minute_count_what_calls_used_not_the_estimate():
    ledger = Ledger(Limits(tpm=1000))
    ticket, _ = ledger.try_acquire("p", 900, now=0.0)  # estimated 900 ...
    ledger.release(ticket, 300, now=1.0)  # ... used 300
    second, _ = ledger.try_acquire("p", 600, now=2.0)
    assert second is not None
    ledger.release(second, 600, now=3.0)
    third, wait = ledger.try_acquire("p", 200, now=4.0)
    assert third is None and wait == pytest.approx(56.0)  # the first call's 300 leave at t=60
    # A call larger than the whole budget still runs once the window is empty.
    huge, _ = ledger.try_acquire("p", 5000, now=70.0)
    assert huge is not None


def test_a_429_pauses_the_provider_for_everyone_and_a_dead_callers_slot_comes_back():
    ledger = Ledger(Limits(concurrency=1, lease_s=30.0))
    held, _ = ledger.try_acquire("p", 1, now=0.0)  # its worker dies: never released
    assert held is not None
    assert ledger.try_acquire("p", 1, now=29.0)[0] is None
    freed, _ = ledger.try_acquire("p", 1, now=30.5)
    assert freed is not None
    ledger.release(freed, 1, now=31.0)
    ledger.backoff("p", 10.0, now=31.0)
    ticket, wait = ledger.try_acquire("p", 1, now=32.0)
    assert ticket is None and wait == pytest.approx(9.0)
    assert ledger.snapshot(now=32.0)["p"]["pauses"] == 1


class FakeTime:
    """A clock that moves only when someone sleeps."""

    def __init__(self):
        self.now = 0.0
        self.slept: list[float] = []

    def clock(self) -> float:
        return self.now

    def sleep(self, seconds: float) -> None:
        self.slept.append(seconds)
        self.now += seconds


def test_a_429_under_limits_is_waited_out_without_spending_an_attempt():
    sleeps = Sleeps()
    model = scripted("m").enqueue(*[litellm_error("RateLimitError", "slow down")] * 3, "done")
    # Two attempts would not survive three 429s ...
    with pytest.raises(LLMError, match="after 2 attempts"):
        LLMClient(LLMSettings(attempts=2, max_wait_s=1.0), sleep=sleeps).complete(MSG, "fake/m", temperature=0.0)
    model.queue.clear()
    model.enqueue(*[litellm_error("RateLimitError", "slow down")] * 3, "done")
    time = FakeTime()
    limiter = LocalLimiter(Limits(concurrency=2), clock=time.clock)
    # ... but under the bench's limits they pause the provider and the call goes on.
    with limits.installed(limiter):
        done = LLMClient(LLMSettings(attempts=2), sleep=time.sleep).complete(MSG, "fake/m", temperature=0.0)
    assert done.text == "done" and done.attempts == 1
    assert time.now == pytest.approx(1 + 2 + 4, abs=0.01)  # growing pauses, no Retry-After given
    snapshot = limiter.ledger.snapshot(now=time.now)["fake"]
    assert snapshot["pauses"] == 3 and snapshot["in_flight"] == 0


def test_waiting_out_429s_has_an_end():
    scripted("m").enqueue(*[litellm_error("RateLimitError", "slow down")] * 20)
    time = FakeTime()
    limiter = LocalLimiter(Limits(concurrency=1, rate_limit_wait_s=3.0), clock=time.clock)
    with limits.installed(limiter), pytest.raises(LLMError, match="RateLimitError"):
        LLMClient(LLMSettings(attempts=1), sleep=time.sleep).complete(MSG, "fake/m", temperature=0.0)
    assert 3.0 <= time.now < 8.0


def test_local_bench_concurrency_one_lets_one_call_run_at_a_time(tmp_path):
    model = scripted("limited")
    model.default = plan_reply
    model.latency_s = 0.15
    folder = problem_folder(tmp_path, count=4)
    result = CliRunner().invoke(app, ["bench", str(folder), "--planner", "io", "--model", "fake/limited",
                                      "--out", str(tmp_path / "run"), "--cache", "off", "--jobs", "4",
                                      "--concurrency", "1", "--rpm", "1000", "--tpm", "1000000"])
    assert result.exit_code == 0, result.stderr
    calls = Store().calls(limit=100)
    assert len(calls) == 4
    spans = sorted((c.at - c.latency_s, c.at) for c in calls)
    assert all(later[0] >= earlier[1] - 0.02 for earlier, later in zip(spans, spans[1:], strict=False)), spans
    assert limits.current() is None  # the bench's limiter is gone with the bench
