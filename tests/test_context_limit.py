"""Conversation planners keep within the model's context window (issue 13, item 1)."""

import pytest

from qplan.core.errors import ContextExhaustedError
from qplan.llm.context import fit, planner_defaults
from qplan.llm.fake import scripted
from tests.planner_helpers import calls, run

WRONG = "Think: try.\nAction Sequence: unstack(a,b), stack(a,c), pick-up(b)"  # refused at index 2: never solves


def words(messages):
    return sum(len(m["content"].split()) for m in messages)


def test_boomerang_trims_old_turns_to_fit_a_small_context(tmp_path):
    scripted("planner").context_tokens = 700
    result, trace, model = run(tmp_path, "boomerang", default=WRONG, max_steps=8, max_tokens=50)
    sent = [r.messages for r in model.history]
    assert len(sent) == 8 and result.status == "step_limit"
    # Every request fitted the window with room for the 50-token reply ...
    assert max(words(m) for m in sent) <= 700 - 50
    # ... it would not have without trimming: the untrimmed conversation grows past it.
    assert words(sent[0]) + 7 * (words(sent[1]) - words(sent[0])) > 700
    trimmed = [m for m in sent if "were left out to fit the model's context window" in m[1]["content"]]
    assert trimmed, "no request was trimmed"
    # The task and the newest turns always stay: system, first prompt, then the latest feedback.
    for messages in sent:
        assert messages[0]["role"] == "system" and "Description of the world" in messages[0]["content"]
        assert messages[-1]["role"] == "user"
        assert [m["role"] for m in messages[1:]] == ["user", "assistant"] * ((len(messages) - 2) // 2) + ["user"]
    # The trace records what was sent, trimmed.
    assert [c.messages for c in calls(trace)] == sent


def test_a_request_that_cannot_fit_ends_the_run_as_context_exhausted(tmp_path):
    scripted("planner").context_tokens = 120  # smaller than the first prompt itself
    result, trace, model = run(tmp_path, "boomerang", default=WRONG, max_tokens=50)
    assert result.status == "context_exhausted" and not result.success
    assert result.failure_mode == "context_exhausted"
    assert "context window of 120" in result.error and "Traceback" not in result.error
    assert model.history == []  # never sent: it could not succeed


def test_a_context_overflow_from_the_provider_is_never_retried(tmp_path):
    # The client does not know this model's window; the server says the prompt is too long.
    overflow = RuntimeError("Requested tokens (4108) exceed context window of 4096")
    result, _, model = run(tmp_path, "boomerang", overflow, default=WRONG)
    assert len(model.history) == 1  # no retry
    assert result.status == "context_exhausted" and "exceed context window" in result.error


def test_toi_ends_context_exhausted_too(tmp_path):
    scripted("planner").context_tokens = 60
    result, _, model = run(tmp_path, "toi-dfs", default="Actions: unstack(a,b)")
    assert result.status == "context_exhausted" and model.history == []


def test_fit_keeps_the_task_and_drops_the_oldest_pairs():
    messages = [{"role": "system", "content": "s " * 10}, {"role": "user", "content": "task " * 10}]
    for turn in range(5):
        messages += [{"role": "assistant", "content": f"reply{turn} " * 10},
                     {"role": "user", "content": f"feedback{turn} " * 10}]
    count = words
    kept = fit(messages, window=90, reply_tokens=10, count=count)
    assert count(kept) <= 80
    assert kept[0] == messages[0] and kept[1]["content"].startswith(messages[1]["content"])
    assert kept[-2:] == messages[-2:]
    assert "reply0" not in str(kept) and "6 earlier messages" in kept[1]["content"]
    assert fit(messages, window=1000, reply_tokens=10, count=count) is messages
    with pytest.raises(ContextExhaustedError, match="context window of 30"):
        fit(messages, window=30, reply_tokens=10, count=count)


def test_local_models_get_short_defaults_and_the_user_wins():
    assert planner_defaults("local/gemma3-270m")["max_tokens"] <= 128
    assert planner_defaults("openai/gpt-4o") == {}


def test_a_provider_error_message_carries_no_traceback(tmp_path):
    broken = RuntimeError('weights damaged\nTraceback (most recent call last):\n  File "x.py", line 1')
    result, _, model = run(tmp_path, "boomerang", broken, broken, broken, broken, default=WRONG)
    assert result.status == "error" and "weights damaged" in result.error
    assert "Traceback" not in result.error and 'File "x.py"' not in result.error


def test_hosted_windows_come_from_litellms_table_offline():
    from qplan.llm.context import context_window, token_counter

    assert context_window("openai/gpt-4o") == 128000  # litellm's bundled model table, no network
    assert context_window("openai/some-server-model") is None  # unknown: never trimmed
    assert 3 <= token_counter("openai/gpt-4o")([{"role": "user", "content": "hello there"}]) <= 12
