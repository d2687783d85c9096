"""--api-key, $QPLAN_API_KEY and the placeholder key for a keyless OpenAI-compatible server on
127.0.0.1 (issue 13, item 4). The server is a real HTTP server speaking the chat-completions
protocol, like llama.cpp's or vLLM's: it accepts any key and records what it was sent."""

import json
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import pytest
from typer.testing import CliRunner

from qplan.cli.main import app
from qplan.llm.store import Store

runner = CliRunner()


class Server:
    def __init__(self):
        self.seen: list[dict] = []
        seen = self.seen

        class Handler(BaseHTTPRequestHandler):
            def do_POST(self):
                body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
                seen.append({"path": self.path, "authorization": self.headers.get("Authorization"), "body": body})
                reply = {"id": "x", "object": "chat.completion", "created": 0, "model": body["model"],
                         "choices": [{"index": 0, "finish_reason": "stop",
                                      "message": {"role": "assistant", "content": "hello from the server"}}],
                         "usage": {"prompt_tokens": 3, "completion_tokens": 4, "total_tokens": 7}}
                data = json.dumps(reply).encode()
                self.send_response(200)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

            def log_message(self, *args):
                pass

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.base = f"http://127.0.0.1:{self.httpd.server_address[1]}/v1"
        threading.Thread(target=self.httpd.serve_forever, daemon=True).start()

    def close(self):
        self.httpd.shutdown()
        self.httpd.server_close()


@pytest.fixture
def server(monkeypatch):
    for name in ("OPENAI_API_KEY", "QPLAN_API_KEY", "HOSTED_VLLM_API_KEY"):
        monkeypatch.delenv(name, raising=False)
    found = Server()
    yield found
    found.close()


def ask(server, *extra, env=None):
    return runner.invoke(app, ["llm", "ask", "openai/tiny", "hi", "--api-base", server.base, "--cache", "off",
                               *extra], env=env)


def test_a_keyless_server_works_with_no_key_at_all(server):
    out = ask(server)
    assert out.exit_code == 0, out.stderr
    assert out.stdout.strip() == "hello from the server"
    assert server.seen[0]["path"] == "/v1/chat/completions"
    assert server.seen[0]["authorization"] == "Bearer no-key"  # the documented placeholder


def test_api_key_is_sent_and_kept_out_of_the_log(server):
    out = ask(server, "--api-key", "sk-test-secret-0123456789")
    assert out.exit_code == 0, out.stderr
    assert server.seen[0]["authorization"] == "Bearer sk-test-secret-0123456789"
    rows = Store().calls(limit=5)
    assert rows and "sk-test-secret" not in json.dumps([row.__dict__ for row in rows])


def test_the_key_can_come_from_qplan_api_key(server):
    out = ask(server, env={"QPLAN_API_KEY": "from-the-environment"})
    assert out.exit_code == 0, out.stderr
    assert server.seen[0]["authorization"] == "Bearer from-the-environment"


def test_solve_and_bench_reach_the_server_too(server, tmp_path):
    from tests.bench_helpers import problem_folder

    folder = problem_folder(tmp_path, count=1)
    out = runner.invoke(app, ["solve", str(folder / "p001.pddl"), "--planner", "io", "--model", "openai/tiny",
                              "--api-base", server.base, "--api-key", "sk-bench-secret-987654321", "--json"])
    assert out.exit_code == 1  # the reply is no plan; the call itself went through
    assert json.loads(out.stdout)["llm_calls"] == len(server.seen) >= 1  # the first ask and format re-prompts
    run = tmp_path / "run"
    out = runner.invoke(app, ["bench", str(folder), "--planner", "io", "--model", "openai/tiny", "--api-base",
                              server.base, "--api-key", "sk-bench-secret-987654321", "--out", str(run)])
    assert out.exit_code == 0, out.stderr
    assert all(s["authorization"] == "Bearer sk-bench-secret-987654321" for s in server.seen)
    manifest = (run / "run.json").read_text()
    assert "sk-bench-secret" not in manifest
    assert "sk-bench-secret" not in (run / "results.jsonl").read_text()
    assert all("sk-bench-secret" not in p.read_text() for p in (run / "traces").iterdir())


def test_missing_credentials_without_a_server_is_a_clear_usage_error(monkeypatch):
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    monkeypatch.delenv("QPLAN_API_KEY", raising=False)
    out = runner.invoke(app, ["llm", "ask", "openai/gpt-4o", "hi", "--cache", "off"])
    assert out.exit_code == 2
    assert out.stderr.startswith("qplan: model openai/gpt-4o: missing credentials: pass --api-key")
    assert out.stderr.count("\n") == 1


def test_the_recorded_bench_command_leaves_the_key_out(monkeypatch):
    from qplan.cli.bench import _command

    monkeypatch.setattr("sys.argv", ["qplan", "bench", "p", "--api-key", "sk-abc-123456", "--api-key=sk-def-654321"])
    assert _command() == ["qplan", "bench", "p", "--api-key", "[redacted]", "--api-key=[redacted]"]
