import json

from typer.testing import CliRunner

from qplan.cli.main import app
from qplan.llm.fake import scripted

runner = CliRunner()


def test_ask_log_and_stats():
    scripted("cli").enqueue("Action: stack(a,b)")
    result = runner.invoke(app, ["llm", "ask", "fake/cli", "what now?", "--json"])
    assert result.exit_code == 0, result.stderr
    assert json.loads(result.stdout)["text"] == "Action: stack(a,b)"
    again = runner.invoke(app, ["llm", "ask", "fake/cli", "what now?"])
    assert again.exit_code == 0 and again.stdout.strip() == "Action: stack(a,b)" and "cached" in again.stderr

    log = runner.invoke(app, ["llm", "log", "--json"])
    rows = [json.loads(line) for line in log.stdout.splitlines()]
    assert [r["cached"] for r in rows] == [True, False]  # newest first: the hit, then the call
    assert rows[1]["messages"] == [{"role": "user", "content": "what now?"}]
    text = runner.invoke(app, ["llm", "log", "--full"]).stdout
    assert "what now?" in text and "[hit]" in text and "[call]" in text

    stats = json.loads(runner.invoke(app, ["llm", "stats", "--json"]).stdout)
    assert stats == [{"model": "fake/cli", "calls": 2, "cache_hits": 1, "errors": 0, "prompt_tokens": 4,
                      "completion_tokens": 4, "cost_usd": None, "latency_s": stats[0]["latency_s"]}]
    table = runner.invoke(app, ["llm", "stats"]).stdout
    assert "fake/cli" in table and "unknown" in table


def test_model_errors_are_one_line():
    result = runner.invoke(app, ["llm", "ask", "fake/empty", "hi"])
    assert result.exit_code == 1
    assert result.stderr.strip() == "qplan: fake model empty has no reply queued"
    result = runner.invoke(app, ["llm", "ask", "weird/model", "hi"])
    assert result.exit_code == 2 and "cannot tell the provider" in result.stderr
    result = runner.invoke(app, ["llm", "ask", "fake/x", "hi", "--cache", "only"])
    assert result.exit_code == 1 and "cache only" in result.stderr


def test_stats_with_no_calls():
    assert "no model calls logged" in runner.invoke(app, ["llm", "stats"]).stdout
