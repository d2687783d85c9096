"""A real OpenAI-compatible HTTP server on 127.0.0.1 that can be told to misbehave.

``mode`` decides every reply: ``ok`` (a plan-shaped answer built from the prompt), ``echo``
(the same, plus whatever ``echo`` holds, e.g. an API key), ``429``/``500``/``401`` (that
status), ``badjson`` (a 200 whose body is not JSON), ``hang`` (never answers until the server
stops) and ``429-once`` (one 429, then ``ok``).
"""

from __future__ import annotations

import json
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

from tests.bench_helpers import plan_reply


class FaultServer:
    def __init__(self, mode: str = "ok"):
        self.mode = mode
        self.echo = ""
        self.requests = 0
        self._stop = threading.Event()
        self._lock = threading.Lock()
        server = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args):  # quiet
                pass

            def do_POST(self):
                length = int(self.headers.get("Content-Length") or 0)
                body = json.loads(self.rfile.read(length) or b"{}")
                with server._lock:
                    server.requests += 1
                    mode = server.mode
                    if mode == "429-once":
                        server.mode = "ok"
                        mode = "429"
                if mode == "hang":
                    server._stop.wait(60)
                    return
                if mode in ("429", "500", "401"):
                    self._send(int(mode), {"error": {"message": f"injected {mode}", "type": "injected",
                                                     "code": mode}})
                    return
                if mode == "badjson":
                    self._raw(200, b"{this is not json")
                    return
                text = plan_reply(body.get("messages") or [{"content": ""}])
                if mode == "echo":
                    text = f"{text}\nBy the way, my key is {server.echo}."
                self._send(200, {
                    "id": "chatcmpl-1", "object": "chat.completion", "created": 0, "model": body.get("model", "m"),
                    "choices": [{"index": 0, "finish_reason": "stop",
                                 "message": {"role": "assistant", "content": text}}],
                    "usage": {"prompt_tokens": 10, "completion_tokens": 5, "total_tokens": 15},
                })

            def _send(self, status, payload):
                self._raw(status, json.dumps(payload).encode(), "application/json")

            def _raw(self, status, data, kind="text/plain"):
                self.send_response(status)
                self.send_header("Content-Type", kind)
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.httpd.daemon_threads = True
        self.thread = threading.Thread(target=self.httpd.serve_forever, daemon=True)

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.httpd.server_address[1]}/v1"

    def __enter__(self) -> FaultServer:
        self.thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self.httpd.shutdown()
        self.httpd.server_close()
