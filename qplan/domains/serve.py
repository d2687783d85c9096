"""The server side of the served-world protocol (see qplan.domains.served): any loaded problem
as a FastAPI application, for ``qplan serve-world``.

States are handed out as small integers: the server keeps every state it has made, and the
same state always gets the same number, so clients may compare tokens. A token it never handed
out (or one from before a restart) is answered with 404 and ``unknown_state``.
"""

from __future__ import annotations

import secrets
import threading
import time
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
        from fastapi import Body, FastAPI, Request
        from fastapi.responses import JSONResponse
    except ImportError:
        raise MissingDependencyError("qplan serve-world needs FastAPI and uvicorn: pip install 'qplan[serve]' "
                                     "(make install does)") from None
    if not token:
        raise UsageError("the world server needs a token")
    world = problem.world
    table = StateTable()
    lock = threading.Lock()  # world models are not assumed to be thread-safe
    expected = f"Bearer {token}".encode()

    def entry(state: Hashable) -> dict:
        with lock:
            return {"state": table.token(state), "facts": list(world.state_facts(state)),
                    "valid_actions": list(world.valid_actions(state)), "goal": bool(world.is_goal(state)),
                    "unmet": list(world.unmet_goals(state))}

    with lock:
        initial = world.initial_state()
        info = {"protocol": PROTOCOL, "name": world.name, "style": getattr(world, "style", "generic"),
                "key": problem.key, "domain_name": problem.domain_name, "optimal_length": problem.optimal_length,
                "kind": problem.kind, "backend": problem.backend, "problem_sha256": _digest(problem),
                "goal_text": world.describe_goal(), "goal_facts": list(world.goal_facts()),
                "objects": list(world.objects()), "action_names": list(world.action_names())}

    app = FastAPI(title=f"qplan world: {problem.key}", docs_url=None, redoc_url=None, openapi_url=None)

    @app.middleware("http")
    async def check_token(request: Request, call_next):
        given = request.headers.get("authorization", "").encode()
        if not secrets.compare_digest(given, expected):
            return JSONResponse({"error": "wrong or missing token"}, status_code=401)
        return await call_next(request)

    def known(token_value: object) -> Hashable:
        state = table.state(token_value)
        if state is None:
            raise _UnknownState(token_value)
        return state

    @app.exception_handler(_UnknownState)
    async def unknown_state(_request: Request, exc: _UnknownState):
        return JSONResponse({"unknown_state": True, "error": f"no state {exc.token!r} was handed out by "
                             "this server"}, status_code=404)

    @app.post("/v1/world")
    def world_info(body: dict = Body(default={})) -> dict:
        return {**info, "initial": entry(initial), "states_known": len(table)}

    @app.post("/v1/state")
    def state_info(body: dict = Body(...)) -> dict:
        return entry(known(body.get("state")))

    @app.post("/v1/step")
    def step(body: dict = Body(...)) -> dict:
        state = known(body.get("state"))
        if delay_s:
            time.sleep(delay_s)
        try:
            with lock:
                nxt = world.step(state, str(body.get("action", "")))
        except InvalidAction as exc:
            return {"refused": str(exc)}
        return {"next": entry(nxt)}

    @app.post("/v1/describe")
    def describe(body: dict = Body(...)) -> dict:
        state = known(body.get("state"))
        with lock:
            return {"text": world.describe_state(state)}

    @app.post("/v1/domain")
    def domain(body: dict = Body(default={})) -> dict:
        with lock:
            return {"text": world.describe_domain(str(body.get("variant", "")))}

    @app.post("/v1/parse")
    def parse(body: dict = Body(...)) -> dict:
        try:
            with lock:
                return {"action": world.parse_action(str(body.get("text", "")))}
        except ActionSyntaxError as exc:
            return {"syntax_error": str(exc)}

    @app.post("/v1/find")
    def find(body: dict = Body(...)) -> dict:
        with lock:
            return {"actions": list(world.find_actions(str(body.get("text", ""))))}

    @app.post("/v1/paper")
    def paper(body: dict = Body(...)) -> dict:
        with lock:
            return {"text": world.paper_action_form(str(body.get("action", "")))}

    return app


class _UnknownState(Exception):
    def __init__(self, token: object):
        super().__init__(f"unknown state {token!r}")
        self.token = token
