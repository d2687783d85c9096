import json
import sqlite3
import subprocess
import sys
import threading
import time

import pytest

from qplan.core.errors import CacheMissError, LLMAuthError, LLMError, TranscriptError, UsageError
from qplan.llm import client as client_module
from qplan.llm.client import LLMClient, LLMSettings, cache_key
from qplan.llm.fake import scripted
from qplan.llm.providers import import_litellm
from qplan.llm.store import MIGRATIONS, Store

MSG = [{"role": "system", "content": "You plan."}, {"role": "user", "content": "State: a. Goal: b."}]


def litellm_error(name: str, message: str = "boom"):
    litellm = import_litellm()
    cls = getattr(litellm, name)
    if name == "Timeout":
        return cls(message, model="m", llm_provider="fake")
    return cls(message, llm_provider="fake", model="m")


def test_fake_model_goes_through_client_cache_and_log():
    model = scripted("m").enqueue("Action: pick-up(a)")
    client = LLMClient(run_id="run-1")
    done = client.complete(MSG, "fake/m", temperature=0.0, seed=1, metadata={"problem": "x/p.pddl"})
    assert done.text == "Action: pick-up(a)" and not done.cached
    assert done.prompt_tokens == 6 and done.completion_tokens == 2
    assert done.cost_usd is None  # litellm has no price for it: unknown, never a made-up 0
    assert model.history[0].messages == MSG
    assert model.history[0].metadata == {"problem": "x/p.pddl", "call_index": 0}
    assert model.history[0].params["seed"] == 1
    rows = client.store.calls(run_id="run-1")
    assert len(rows) == 1 and rows[0].response == "Action: pick-up(a)" and rows[0].messages == MSG


def test_same_request_hits_the_cache_in_a_new_client_and_another_process(qplan_home):
    scripted("m").enqueue("first")
    LLMClient().complete(MSG, "fake/m", temperature=0.0)
    again = LLMClient().complete(MSG, "fake/m", temperature=0.0)
    assert again.cached and again.text == "first"
    code = (
        "from qplan.llm.client import LLMClient\n"
        f"d = LLMClient().complete({MSG!r}, 'fake/m', temperature=0.0)\n"
        "print(d.cached, d.text)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={**__import__("os").environ, "QPLAN_HOME": str(qplan_home)}).stdout
    assert out.strip() == "True first"


def test_own_providers_answer_without_importing_litellm_and_as_litellm_would(qplan_home):
    # A process that only replays or runs scripted models never pays for importing litellm.
    code = (
        "import sys\n"
        "from qplan.llm.client import LLMClient, LLMSettings\n"
        "from qplan.llm.fake import scripted\n"
        "scripted('m').default = 'Action: stack(a, b)'\n"
        f"d = LLMClient(LLMSettings(cache='off')).complete({MSG!r}, 'fake/m', temperature=0.0, seed=3)\n"
        "print(d.text, d.prompt_tokens, d.completion_tokens, d.cost_usd, 'litellm' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={**__import__("os").environ, "QPLAN_HOME": str(qplan_home)}).stdout
    assert out.split() == ["Action:", "stack(a,", "b)", "6", "3", "None", "False"]
    # Through litellm's own completion the registered provider gives the same reply and usage.
    model = scripted("same").enqueue("Action: stack(a, b)", "Action: stack(a, b)")
    direct = LLMClient(LLMSettings(cache="off")).complete(MSG, "fake/same", temperature=0.0, seed=3)
    routed = import_litellm().completion(model="fake/same", messages=MSG, temperature=0.0, seed=3)
    assert routed.choices[0].message.content == direct.text
    assert (routed.usage.prompt_tokens, routed.usage.completion_tokens) == (direct.prompt_tokens,
                                                                           direct.completion_tokens)
    assert model.history[0].params["seed"] == model.history[1].params["seed"] == 3


@pytest.mark.parametrize(
    "change",
    [{"temperature": 0.5}, {"seed": 2}, {"max_tokens": 10}, {"stop": ["\n"]}, {"model": "fake/other"},
     {"messages": MSG[:1]}, {"api_base": "http://127.0.0.1:9"}],
)
def test_any_parameter_change_misses_the_cache(change):
    base = {"temperature": 0.0, "seed": 1, "max_tokens": None, "stop": None}
    scripted("m").enqueue("base")
    scripted("other").enqueue("other")
    LLMClient().complete(MSG, "fake/m", **base)
    model = change.pop("model", "fake/m")
    messages = change.pop("messages", MSG)
    settings = LLMSettings(api_base=change.pop("api_base", None))
    scripted(model.split("/")[1]).enqueue("changed")
    done = LLMClient(settings).complete(messages, model, **{**base, **change})
    assert not done.cached


def test_cache_key_is_stable_and_order_independent():
    a = cache_key("m", MSG, {"temperature": 0.7, "seed": 1}, 0)
    b = cache_key("m", MSG, {"seed": 1, "temperature": 0.7}, 0)
    assert a == b and len(a) == 64
    assert cache_key("m", MSG, {"temperature": 0.7, "seed": 1}, 1) != a


def test_samples_at_positive_temperature_are_numbered_and_replayed_in_order():
    scripted("m").enqueue("one", "two")
    first = LLMClient()
    replies = [first.complete(MSG, "fake/m", temperature=0.7) for _ in range(2)]
    assert [r.text for r in replies] == ["one", "two"] and [r.sample_index for r in replies] == [0, 1]
    rerun = LLMClient(LLMSettings(cache="only"))
    assert [rerun.complete(MSG, "fake/m", temperature=0.7).text for _ in range(2)] == ["one", "two"]


def test_cache_off_always_calls_and_stores_nothing():
    model = scripted("m").enqueue("a", "b")
    client = LLMClient(LLMSettings(cache="off"))
    assert client.complete(MSG, "fake/m", temperature=0.0).text == "a"
    assert client.complete(MSG, "fake/m", temperature=0.0).text == "b"
    assert len(model.history) == 2
    assert client.store.get(cache_key("fake/m", MSG, {"temperature": 0.0, "seed": None, "max_tokens": None,
                                                      "stop": None, "api_base": None}, 0)) is None
    assert len(client.store.calls()) == 2  # still logged


def test_cache_only_miss_is_an_error_and_is_logged():
    with pytest.raises(CacheMissError, match="cache only"):
        LLMClient(LLMSettings(cache="only"), run_id="r").complete(MSG, "fake/m")
    rows = Store().calls(run_id="r")
    assert rows and "cache only" in rows[0].error
    assert scripted("m").history == []


def test_unknown_cache_mode_and_model_string_are_usage_errors():
    with pytest.raises(UsageError, match="cache mode"):
        LLMClient(LLMSettings(cache="sometimes"))
    with pytest.raises(UsageError, match="cannot tell the provider"):
        LLMClient().complete(MSG, "nosuchprovider/model")


class Sleeps:
    def __init__(self):
        self.waits = []

    def __call__(self, seconds):
        self.waits.append(seconds)


@pytest.mark.parametrize("name", ["RateLimitError", "Timeout", "APIConnectionError", "InternalServerError",
                                  "ServiceUnavailableError"])
def test_transient_errors_are_retried_with_bounded_backoff(name):
    sleeps = Sleeps()
    scripted("m").enqueue(litellm_error(name), litellm_error(name), "finally")
    client = LLMClient(LLMSettings(attempts=4, max_wait_s=5.0), sleep=sleeps)
    done = client.complete(MSG, "fake/m", temperature=0.0)
    assert done.text == "finally" and done.attempts == 3
    assert len(sleeps.waits) == 2 and all(0 < w <= 5.0 + 1.0 for w in sleeps.waits)


@pytest.mark.parametrize("name, error", [("AuthenticationError", LLMAuthError), ("BadRequestError", LLMAuthError),
                                         ("NotFoundError", LLMAuthError)])
def test_final_errors_are_not_retried(name, error):
    sleeps = Sleeps()
    model = scripted("m").enqueue(litellm_error(name), "never")
    with pytest.raises(error):
        LLMClient(LLMSettings(attempts=4), sleep=sleeps).complete(MSG, "fake/m")
    assert sleeps.waits == [] and len(model.history) == 1


def test_retries_give_up_after_the_configured_attempts():
    sleeps = Sleeps()
    scripted("m").enqueue(*[litellm_error("RateLimitError", "slow down")] * 5)
    with pytest.raises(LLMError, match="after 3 attempts") as info:
        LLMClient(LLMSettings(attempts=3, max_wait_s=2.0), sleep=sleeps).complete(MSG, "fake/m")
    assert len(sleeps.waits) == 2 and max(sleeps.waits) <= 3.0
    assert "\n" not in str(info.value)


def test_backoff_grows_exponentially_until_the_cap():
    sleeps = Sleeps()
    scripted("m").enqueue(*[litellm_error("RateLimitError")] * 7, "ok")
    LLMClient(LLMSettings(attempts=8, max_wait_s=8.0), sleep=sleeps).complete(MSG, "fake/m")
    assert len(sleeps.waits) == 7
    floors = [min(2 ** i, 8.0) for i in range(7)]
    assert all(f <= w <= f + 1.0 for f, w in zip(floors, sleeps.waits, strict=True))


def test_api_keys_never_reach_errors_logs_or_cache(monkeypatch, qplan_home):
    secret = "sk-test-0123456789abcdef"
    monkeypatch.setenv("OPENAI_API_KEY", secret)
    scripted("m").enqueue(litellm_error("AuthenticationError", f"Incorrect API key provided: {secret}"))
    with pytest.raises(LLMAuthError) as info:
        LLMClient().complete(MSG, "fake/m")
    assert secret not in str(info.value) and "[redacted]" in str(info.value)
    scripted("m").enqueue(f"echo {secret}")
    LLMClient().complete(MSG, "fake/m", temperature=0.0)
    raw = b"".join(p.read_bytes() for p in qplan_home.glob("llm.sqlite3*"))
    assert secret.encode() not in raw.replace(b"echo " + secret.encode(), b"")
    for row in Store().calls():
        assert secret not in json.dumps(row.params) and secret not in (row.error or "")


def test_concurrency_limit_is_shared_by_all_threads(monkeypatch):
    in_flight, peak, lock = [0], [0], threading.Lock()

    def slow(messages):
        with lock:
            in_flight[0] += 1
            peak[0] = max(peak[0], in_flight[0])
        time.sleep(0.05)
        with lock:
            in_flight[0] -= 1
        return "ok"

    client_module.set_concurrency(2)
    try:
        scripted("m").enqueue(*[slow] * 8)
        threads = [threading.Thread(target=LLMClient(LLMSettings(cache="off")).complete,
                                    args=(MSG, "fake/m"), kwargs={"temperature": 0.0}) for _ in range(8)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
    finally:
        client_module.set_concurrency(8)
    assert peak[0] == 2


def test_replay_model_answers_the_nth_call_of_each_problem(tmp_path):
    transcript = tmp_path / "t.jsonl"
    transcript.write_text(json.dumps({"problem": "gb/instance-5.pddl", "responses": ["r1", "r2"]}) + "\n"
                          + json.dumps({"problem": "gb/instance-6.pddl", "responses": ["s1"]}) + "\n")
    model = f"replay/{transcript}"
    client = LLMClient(LLMSettings(cache="off"))
    meta = {"problem": "gb/instance-5.pddl"}
    assert client.complete(MSG, model, metadata=meta).text == "r1"
    assert client.complete(MSG, model, metadata={"problem": "gb/instance-6.pddl"}).text == "s1"
    assert client.complete(MSG, model, metadata=meta).text == "r2"
    with pytest.raises(TranscriptError, match="transcript exhausted"):
        client.complete(MSG, model, metadata=meta)
    with pytest.raises(TranscriptError, match="no responses for problem"):
        client.complete(MSG, model, metadata={"problem": "gb/other.pddl"})


def test_replay_call_numbers_survive_cache_hits(tmp_path):
    """A rerun that hits the cache for early calls must still get the later responses right."""
    transcript = tmp_path / "t.jsonl"
    transcript.write_text(json.dumps({"problem": "p", "responses": ["r1", "r2"]}) + "\n")
    model = f"replay/{transcript}"
    LLMClient().complete(MSG, model, temperature=0.0, metadata={"problem": "p"})
    rerun = LLMClient()
    assert rerun.complete(MSG, model, temperature=0.0, metadata={"problem": "p"}).cached
    other = [{"role": "user", "content": "second prompt"}]
    assert rerun.complete(other, model, temperature=0.0, metadata={"problem": "p"}).text == "r2"


def test_bad_transcript_is_a_clear_error(tmp_path):
    bad = tmp_path / "bad.jsonl"
    bad.write_text("{not json}\n")
    with pytest.raises(TranscriptError, match="bad.jsonl:1"):
        LLMClient().complete(MSG, f"replay/{bad}", metadata={"problem": "p"})
    with pytest.raises(TranscriptError, match="not found"):
        LLMClient().complete(MSG, f"replay/{tmp_path}/none.jsonl", metadata={"problem": "p"})


def test_migrations_are_applied_once_in_order(qplan_home):
    store = Store()
    assert store.applied_migrations() == [name for name, _ in MIGRATIONS]
    Store()  # reopening applies nothing twice
    conn = sqlite3.connect(store.path)
    assert conn.execute("SELECT COUNT(*) FROM migrations").fetchone()[0] == len(MIGRATIONS)
    assert conn.execute("PRAGMA journal_mode").fetchone()[0] == "wal"


HAMMER = """
import sys
from qplan.llm.store import Store, CachedReply
store = Store()
worker = sys.argv[1]
for i in range(60):
    store.put(f"{worker}-{i}", "fake/m", CachedReply(f"text {i}", 1, 2, None))
    store.log_call(run_id=worker, model="fake/m", params={}, messages=[{"role": "user", "content": str(i)}],
                   response="r", prompt_tokens=1, completion_tokens=1, cost_usd=None, latency_s=0.0,
                   cached=False, cache_key=None, error=None, attempts=1)
"""


def test_concurrent_processes_do_not_corrupt_the_database(qplan_home):
    procs = [subprocess.Popen([sys.executable, "-c", HAMMER, f"w{n}"]) for n in range(4)]
    assert all(p.wait(timeout=120) == 0 for p in procs)
    conn = sqlite3.connect(qplan_home / "llm.sqlite3")
    assert conn.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    assert conn.execute("SELECT COUNT(*) FROM calls").fetchone()[0] == 240
    assert conn.execute("SELECT COUNT(*) FROM cache").fetchone()[0] == 240
    assert conn.execute("SELECT COUNT(DISTINCT run_id) FROM calls").fetchone()[0] == 4
