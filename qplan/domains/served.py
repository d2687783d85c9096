"""A world model that lives in another process, reached over HTTP (``qplan serve-world``).

The protocol (version 1) is JSON over POST, one endpoint per question, every request carrying
``Authorization: Bearer $QPLAN_WORLD_TOKEN``:

``/v1/world``     {} -> what the problem is (name, style, key, goal, objects, ...) and the
                  initial state
``/v1/state``     {state} -> the state's facts, valid actions and goal test
``/v1/step``      {state, action} -> {next: <state as /v1/state gives it>} or {refused: reason}
``/v1/describe``  {state} -> {text}
``/v1/domain``    {variant} -> {text}
``/v1/parse``     {text} -> {action} or {syntax_error: reason}
``/v1/find``      {text} -> {actions}
``/v1/paper``     {action} -> {text}

States are opaque JSON values the server hands out and reads back; the client never looks
inside one. Every answer about a state comes with the state, so one round trip per new state
suffices: the client keeps what it learnt (a world model is deterministic, so nothing it learnt
goes stale), and only ``step`` -- the world-model query itself -- always goes to the server.

Every question is a pure function of its arguments, so every one is retried (connection
refused, timeout, a 5xx answer, a reply that is not JSON) before the run is given up as an
infrastructure error (:class:`WorldServiceError`); a refused token is not retried.
"""

from __future__ import annotations

import json
import os
import threading
import time
from collections.abc import Hashable

from qplan.core.errors import (
    ActionSyntaxError,
    InvalidAction,
    MissingDependencyError,
    UsageError,
    WorldAuthError,
    WorldServiceError,
)

PROTOCOL = 1
TOKEN_VAR = "QPLAN_WORLD_TOKEN"
TIMEOUT_VAR = "QPLAN_WORLD_TIMEOUT"  # seconds one request may take (default 30)
RETRIES_VAR = "QPLAN_WORLD_RETRIES"  # retries of a failed request (default 2)
DEFAULT_TIMEOUT_S = 30.0
DEFAULT_RETRIES = 2
BACKOFF_S = 0.25


def token_from_env(where: str) -> str:
    token = os.environ.get(TOKEN_VAR, "").strip()
    if not token:
        raise UsageError(f"{where} needs a shared token: set ${TOKEN_VAR} (the same on the server and the client)")
    return token


def _float_env(name: str, default: float) -> float:
    raw = os.environ.get(name, "").strip()
    try:
        return float(raw) if raw else default
    except ValueError:
        raise UsageError(f"${name} must be a number of seconds, not {raw!r}") from None


def state_key(value: object) -> Hashable:
    """A state token as a hashable value: the token itself, or its canonical JSON text."""
    if isinstance(value, str | int) and not isinstance(value, bool):
        return value
    return json.dumps(value, sort_keys=True, separators=(",", ":"))


class ServedWorld:
    """The client: a :class:`qplan.core.world.WorldModel` whose answers come from a server."""

    kind = "world"

    def __init__(self, url: str, token: str | None = None, timeout_s: float | None = None,
                 retries: int | None = None):
        try:
            import httpx
        except ImportError:
            raise MissingDependencyError("a served world needs httpx: pip install 'qplan[serve]' "
                                         "(make install does)") from None
        self.url = url
        self.timeout_s = timeout_s if timeout_s is not None else _float_env(TIMEOUT_VAR, DEFAULT_TIMEOUT_S)
        self.retries = int(retries if retries is not None else _float_env(RETRIES_VAR, DEFAULT_RETRIES))
        self._token = token or token_from_env(f"the served world at {url}")
        self._httpx = httpx
        self._client: httpx.Client | None = None
        self._lock = threading.Lock()
        self._states: dict[Hashable, dict] = {}
        self._tokens: dict[Hashable, object] = {}  # state key -> the JSON the server sent
        self._descriptions: dict[Hashable, str] = {}
        self._parsed: dict[str, tuple[str | None, str | None]] = {}
        self._found: dict[str, list[str]] = {}
        self._domain_text: dict[str, str] = {}
        self._paper: dict[str, str] = {}
        #: every request: (endpoint, seconds), in order
        self.latencies: list[tuple[str, float]] = []
        info = self._post("world", {})
        if info.get("protocol") != PROTOCOL:
            raise WorldServiceError(f"the world server at {url} speaks protocol {info.get('protocol')!r}, "
                                    f"not {PROTOCOL}; use the same qplan version on both sides")
        self.info = info
        self.name = str(info["name"])
        self.style = str(info.get("style") or "generic")
        self.backend = "served"
        self._initial = self._remember(info["initial"])

    # -- the transport ----------------------------------------------------------------------
    def __getstate__(self):
        raise TypeError("a served world is not shipped between processes: ship its URL")

    def _http(self):
        if self._client is None:
            import socket

            # Requests go out as headers then body: without TCP_NODELAY the body would wait
            # for the server's delayed ACK.
            transport = self._httpx.HTTPTransport(socket_options=[(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)])
            self._client = self._httpx.Client(timeout=self.timeout_s, transport=transport, trust_env=False,
                                              headers={"Authorization": f"Bearer {self._token}"})
        return self._client

    def _post(self, endpoint: str, body: dict) -> dict:
        httpx = self._httpx
        last = ""
        for attempt in range(self.retries + 1):
            if attempt:
                time.sleep(BACKOFF_S * 2 ** (attempt - 1))
            started = time.perf_counter()
            try:
                reply = self._http().post(f"{self.url}/v1/{endpoint}", json=body)
            except httpx.TimeoutException:
                last = f"no answer within {self.timeout_s:g} s (${TIMEOUT_VAR})"
                continue
            except httpx.HTTPError as exc:
                last = f"cannot connect ({' '.join(str(exc).split())[:160] or type(exc).__name__})"
                continue
            finally:
                self.latencies.append((endpoint, time.perf_counter() - started))
            if reply.status_code in (401, 403):
                raise WorldAuthError(f"the world server at {self.url} refused the token (${TOKEN_VAR} differs "
                                     "from the server's)")
            if reply.status_code >= 500:
                last = f"server error {reply.status_code}"
                continue
            try:
                data = reply.json()
            except ValueError:
                last = f"a reply that is not JSON ({_peek(reply.text)})"
                continue
            if not isinstance(data, dict):
                last = f"a reply that is not a JSON object ({_peek(reply.text)})"
                continue
            if reply.status_code == 404 and data.get("unknown_state"):
                # Not retried: the server lost its states (it was restarted) or never made this one.
                raise WorldServiceError(f"the world server at {self.url} does not know the state "
                                        f"{_peek(json.dumps(body.get('state')))} (was it restarted?)")
            if reply.status_code >= 400:
                raise WorldServiceError(f"the world server at {self.url} refused /v1/{endpoint}: "
                                        f"{reply.status_code} {_peek(str(data.get('error') or data))}")
            return data
        tries = self.retries + 1
        raise WorldServiceError(f"the world server at {self.url} failed on /v1/{endpoint}: {last} "
                                f"({tries} {'try' if tries == 1 else 'tries'})")

    @property
    def requests(self) -> int:
        return len(self.latencies)

    def close(self) -> None:
        if self._client is not None:
            self._client.close()
            self._client = None

    # -- what is known of states ------------------------------------------------------------------
    def _remember(self, entry: dict) -> Hashable:
        try:
            key = state_key(entry["state"])
            record = {"facts": list(entry["facts"]), "valid": list(entry["valid_actions"]),
                      "goal": bool(entry["goal"]), "unmet": list(entry.get("unmet") or [])}
        except (KeyError, TypeError) as exc:
            raise WorldServiceError(f"the world server at {self.url} sent a state without {exc}") from None
        with self._lock:
            self._states[key] = record
            self._tokens[key] = entry["state"]
        return key

    def _token_of(self, state: Hashable) -> object:
        return self._tokens.get(state, state)

    def _state(self, state: Hashable) -> dict:
        record = self._states.get(state)
        if record is None:
            self._remember(self._post("state", {"state": self._token_of(state)}))
            record = self._states[state]
        return record

    # -- the world-model protocol --------------------------------------------------------------
    def initial_state(self) -> Hashable:
        return self._initial

    def is_goal(self, state: Hashable) -> bool:
        return self._state(state)["goal"]

    def unmet_goals(self, state: Hashable) -> list[str]:
        return list(self._state(state)["unmet"])

    def valid_actions(self, state: Hashable) -> list[str]:
        return list(self._state(state)["valid"])

    def state_facts(self, state: Hashable) -> list[str]:
        return list(self._state(state)["facts"])

    def step(self, state: Hashable, action: str) -> Hashable:
        answer = self._post("step", {"state": self._token_of(state), "action": action})
        if "refused" in answer:
            raise InvalidAction(str(answer["refused"]))
        if "next" not in answer:
            raise WorldServiceError(f"the world server at {self.url} answered /v1/step with neither next nor refused")
        return self._remember(answer["next"])

    def parse_action(self, text: str) -> str:
        known = self._parsed.get(text)
        if known is None:
            answer = self._post("parse", {"text": text})
            known = (answer.get("action"), answer.get("syntax_error"))
            self._parsed[text] = known
        action, error = known
        if action is None:
            raise ActionSyntaxError(str(error or f"cannot read {text!r} as an action"))
        return str(action)

    def find_actions(self, text: str) -> list[str]:
        if text not in self._found:
            self._found[text] = [str(a) for a in self._post("find", {"text": text}).get("actions", [])]
        return list(self._found[text])

    def describe_state(self, state: Hashable) -> str:
        if state not in self._descriptions:
            self._descriptions[state] = str(self._post("describe", {"state": self._token_of(state)})["text"])
        return self._descriptions[state]

    def describe_domain(self, variant: str = "") -> str:
        if variant not in self._domain_text:
            self._domain_text[variant] = str(self._post("domain", {"variant": variant})["text"])
        return self._domain_text[variant]

    def paper_action_form(self, action: str) -> str:
        if action not in self._paper:
            self._paper[action] = str(self._post("paper", {"action": action})["text"])
        return self._paper[action]

    def describe_goal(self) -> str:
        return str(self.info["goal_text"])

    def goal_facts(self) -> list[str]:
        return list(self.info["goal_facts"])

    def objects(self) -> list[str]:
        return list(self.info["objects"])

    def action_names(self) -> list[str]:
        return list(self.info["action_names"])


def _peek(text: str) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= 80 else text[:77] + "..."
