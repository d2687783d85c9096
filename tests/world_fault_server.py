"""A served world (the protocol of qplan.domains.served, by hand) on 127.0.0.1 that can be told
to misbehave on ``/v1/step``: ``ok``, ``badjson`` (a 200 whose body is not JSON), ``unknown``
(404: the state is not known, as after a restart) or ``500``.

The world is a line 0..3 with ``inc()``; the goal is 3.
"""

from __future__ import annotations

import json
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

GOAL = 3


def entry(n: int) -> dict:
    return {"state": n, "facts": [f"at({n})"], "valid_actions": ["inc()"] if n < GOAL else [],
            "goal": n == GOAL, "unmet": [] if n == GOAL else [f"at({GOAL})"]}


INFO = {"protocol": 1, "name": "line", "style": "generic", "key": "line/three", "domain_name": "line",
        "optimal_length": GOAL, "kind": "world", "backend": "hand-made", "problem_sha256": None,
        "goal_text": f"Reach {GOAL}.", "goal_facts": [f"at({GOAL})"], "objects": [], "action_names": ["inc"]}


class WorldFaultServer:
    def __init__(self, token: str, mode: str = "ok"):
        self.mode = mode
        self.steps = 0
        server = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args):
                pass

            def do_POST(self):
                body = json.loads(self.rfile.read(int(self.headers.get("Content-Length") or 0)) or b"{}")
                if self.headers.get("Authorization") != f"Bearer {token}":
                    return self._send(401, {"error": "wrong token"})
                endpoint = self.path.rsplit("/", 1)[-1]
                if endpoint == "world":
                    return self._send(200, {**INFO, "initial": entry(0)})
                if endpoint == "parse":
                    return self._send(200, {"action": body["text"].strip()})
                if endpoint == "state":
                    return self._send(200, entry(int(body["state"])))
                if endpoint != "step":
                    return self._send(404, {"error": f"no endpoint {endpoint}"})
                server.steps += 1
                if server.mode == "badjson":
                    return self._raw(200, b"<html>this is not json")
                if server.mode == "unknown":
                    return self._send(404, {"unknown_state": True, "error": "no such state"})
                if server.mode == "500":
                    return self._send(500, {"error": "injected"})
                return self._send(200, {"next": entry(int(body["state"]) + 1)})

            def _send(self, status, payload):
                self._raw(status, json.dumps(payload).encode())

            def _raw(self, status, data):
                self.send_response(status)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.httpd.daemon_threads = True
        self.thread = threading.Thread(target=self.httpd.serve_forever, daemon=True)

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.httpd.server_address[1]}"

    def __enter__(self) -> WorldFaultServer:
        self.thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self.httpd.shutdown()
        self.httpd.server_close()
