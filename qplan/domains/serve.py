"""The server side of the served-world protocol (see qplan.domains.served): any loaded problem
as a FastAPI application, for ``qplan serve-world``.

States are handed out as small integers: the server keeps every state it has made, and the
same state always gets the same number, so clients may compare tokens. A token it never handed
out (or one from before a restart) is answered with 404 and ``unknown_state``.
"""

from __future__ import annotations

import asyncio
import secrets
import threading
from collections.abc import Hashable

from qplan.core.errors import ActionSyntaxError, InvalidAction, MissingDependencyError, UsageError
from qplan.core.problem import LoadedProblem
from qplan.domains.served import PROTOCOL


class StateTable:
    """State <-> token, both ways; tokens are never reused."""

    def __init__(self):
        self._ids: dict[Hashable, int] = {}
        self._states: list[Hashable] = []
        self._lock = threading.Lock()

    def token(self, state: Hashable) -> int:
        with self._lock:
            found = self._ids.get(state)
            if found is None:
                found = self._ids[state] = len(self._states)
                self._states.append(state)
            return found

    def state(self, token: object) -> Hashable | None:
        if not isinstance(token, int) or isinstance(token, bool) or not 0 <= token < len(self._states):
            return None
        return self._states[token]

    def __len__(self) -> int:
        return len(self._states)


def _digest(problem: LoadedProblem) -> str | None:
    from qplan.core.digest import problem_digest

    try:
        return problem_digest(problem.problem_path, problem.domain_path)
    except (OSError, TypeError):
        return None


def build_app(problem: LoadedProblem, token: str, delay_s: float = 0.0):
    """The application serving ``problem``'s world; ``delay_s`` is added to every step (a
    stand-in for a simulator whose transitions take time)."""
    try:
        from fastapi import FastAPI
        from fastapi.responses import JSONResponse
    except ImportError:
        raise MissingDependencyError("qplan serve-world needs FastAPI and uvicorn: pip install 'qplan[serve]' "
                                     "(make install does)") from None
    if not token:
        raise UsageError("the world server needs a token")
    world = problem.world
    table = StateTable()
    expected = f"Bearer {token}".encode()

    def entry(state: Hashable) -> dict:
        return {"state": table.token(state), "facts": list(world.state_facts(state)),
                "valid_actions": list(world.valid_actions(state)), "goal": bool(world.is_goal(state)),
                "unmet": list(world.unmet_goals(state))}

    initial = world.initial_state()
    info = {"protocol": PROTOCOL, "name": world.name, "style": getattr(world, "style", "generic"),
            "key": problem.key, "domain_name": problem.domain_name, "optimal_length": problem.optimal_length,
            "kind": problem.kind, "backend": problem.backend, "problem_sha256": _digest(problem),
            "goal_text": world.describe_goal(), "goal_facts": list(world.goal_facts()),
            "objects": list(world.objects()), "action_names": list(world.action_names())}

    app = FastAPI(title=f"qplan world: {problem.key}", docs_url=None, redoc_url=None, openapi_url=None)

    # Handlers are coroutines on one event loop: world calls are quick and never run two at
    # once, and a --delay sleeps without holding anyone else up.
    def route(path: str):
        def register(handler):
            async def endpoint(request):  # a plain Starlette route: no FastAPI parameter parsing
                given = request.headers.get("authorization", "").encode()
                if not secrets.compare_digest(given, expected):
                    return JSONResponse({"error": "wrong or missing token"}, status_code=401)
                try:
                    body = await request.json()
                except ValueError:
                    return JSONResponse({"error": "the request body is not JSON"}, status_code=400)
                if not isinstance(body, dict):
                    return JSONResponse({"error": "the request body is not a JSON object"}, status_code=400)
                try:
                    answer = handler(body)
                    if hasattr(answer, "__await__"):
                        answer = await answer
                except _UnknownState as exc:
                    return JSONResponse({"unknown_state": True, "error": f"no state {exc.token!r} was handed out "
                                         "by this server"}, status_code=404)
                return JSONResponse(answer)

            app.router.add_route(path, endpoint, methods=["POST"])
            return handler

        return register

    def known(token_value: object) -> Hashable:
        state = table.state(token_value)
        if state is None:
            raise _UnknownState(token_value)
        return state

    @route("/v1/world")
    def world_info(body: dict) -> dict:
        return {**info, "initial": entry(initial), "states_known": len(table)}

    @route("/v1/state")
    def state_info(body: dict) -> dict:
        return entry(known(body.get("state")))

    @route("/v1/step")
    async def step(body: dict) -> dict:
        state = known(body.get("state"))
        if delay_s:
            await asyncio.sleep(delay_s)
        try:
            nxt = world.step(state, str(body.get("action", "")))
        except InvalidAction as exc:
            return {"refused": str(exc)}
        return {"next": entry(nxt)}

    @route("/v1/describe")
    def describe(body: dict) -> dict:
        return {"text": world.describe_state(known(body.get("state")))}

    @route("/v1/domain")
    def domain(body: dict) -> dict:
        return {"text": world.describe_domain(str(body.get("variant", "")))}

    @route("/v1/parse")
    def parse(body: dict) -> dict:
        try:
            return {"action": world.parse_action(str(body.get("text", "")))}
        except ActionSyntaxError as exc:
            return {"syntax_error": str(exc)}

    @route("/v1/find")
    def find(body: dict) -> dict:
        return {"actions": list(world.find_actions(str(body.get("text", ""))))}

    @route("/v1/paper")
    def paper(body: dict) -> dict:
        return {"text": world.paper_action_form(str(body.get("action", "")))}

    return app


class _UnknownState(Exception):
    def __init__(self, token: object):
        super().__init__(f"unknown state {token!r}")
        self.token = token
