"""Breadth- and depth-first search over a model's own successor and goal functions.

AutoToS's counting, which the recorded runs report: a state popped from the open list is
skipped when its key was seen; otherwise it is closed, goal-tested, and (when not a goal)
counted as an expansion; every successor appended to the open list counts as generated.

Stdlib only: the sandbox worker runs this next to the model's code.
"""

from __future__ import annotations

import linecache
import re
import time
import traceback
from collections import deque
from collections.abc import Callable


def plain_key(state: object) -> str:
    """The identity AutoToS's first recorded runs used: the state's own text."""
    return str(state)


# AutoToS's identity of a state: a dict's entries in order, list values sorted; anything else,
# its members' strings sorted. The recorded runs ran it from source text, so an exception in
# it (a list holding None and strings, say) was reported as File "<string>", line 223, in _str
# with the failing line. It is compiled here at the same line, under a name of its own that
# ``frame_text`` reports as "<string>" (the model's own code keeps "<string>" without lines).
_IDENTITY_FILE = "<autotos-state-identity>"
_IDENTITY_SOURCE = "\n" * 216 + """def _str(state):
    if isinstance(state, dict):

        res = ""
        for key, val in state.items():
            if isinstance(val, list):
                val = sorted(val)
            res += str(key) + ":" + str(val)
        return res

    return " ".join(sorted(list([str(s) for s in state])))
"""
_namespace: dict = {}
exec(compile(_IDENTITY_SOURCE, _IDENTITY_FILE, "exec"), _namespace)
linecache.cache[_IDENTITY_FILE] = (len(_IDENTITY_SOURCE), None, _IDENTITY_SOURCE.splitlines(True), _IDENTITY_FILE)
state_key: Callable[[object], str] = _namespace["_str"]


# AutoToS iterates what a successor function returned in its own code: the soundness test's
# search at utils/search.py:76 (in bfs), the completeness test at utils/unit_tests.py:17 (in
# completeness_check). A value that cannot be iterated (a function that forgot to return: None)
# fails there, and the feedback names that line, not the model's. Compiled at the same lines
# and reported as "<string>", as the recorded runs report AutoToS's own frames.
_BFS_FILE, _COMPLETENESS_FILE = "<autotos-search>", "<autotos-unit-tests>"
_BFS_SOURCE = "\n" * 20 + "def bfs(successors):\n" + "\n" * 54 + "        for t in successors:\n            return\n"
_COMPLETENESS_SOURCE = ("\n" * 5 + "def completeness_check(llm_successors, state_representation):\n" + "\n" * 10
                        + "    set_of_llm = set(map(state_representation, llm_successors))\n")
for _file, _source in ((_BFS_FILE, _BFS_SOURCE), (_COMPLETENESS_FILE, _COMPLETENESS_SOURCE)):
    exec(compile(_source, _file, "exec"), _namespace)
    linecache.cache[_file] = (len(_source), None, _source.splitlines(True), _file)
_AUTOTOS_FILE = re.compile(r'File "<autotos-[a-z-]+>"')  # these and the checks' (qplan.sandbox.checks)


def iterable_as_in_bfs(successors: object) -> None:
    """Raise, from AutoToS's line in its search, what iterating ``successors`` raises there."""
    _namespace["bfs"](successors)


def listed_as_in_completeness(successors: object) -> list:
    """The successors as a list, iterated as AutoToS's completeness test iterates them."""
    listed: list = []
    _namespace["completeness_check"](successors, listed.append)
    return listed


def frame_text(exc: BaseException) -> list[str]:
    """AutoToS's text for the last frame of an exception's traceback."""
    frames = traceback.extract_tb(exc.__traceback__)[-1:]
    return [_AUTOTOS_FILE.sub('File "<string>"', line) for line in traceback.format_list(frames)]


class TimedOut(BaseException):
    """A model function ran past its time limit (a BaseException, so ``except Exception``
    in the model's code does not swallow it)."""


def search(start: object, successors: Callable[[object], object], is_goal: Callable[[object], object],
           depth_first: bool = False, timeout_s: float | None = None,
           clock: Callable[[], float] = time.time, key: Callable[[object], str] = state_key) -> dict:
    """Search from ``start``; returns the path of states (or None), the counts, and the
    feedback AutoToS gives when a function ran too long."""
    started = clock()
    expansions = generated = 0
    queue: deque[tuple[object, object]] = deque([(start, None)])
    closed: dict[str, object] = {}
    feedback = ""
    while queue:
        if timeout_s and clock() - started > timeout_s:
            feedback += ("Timeout occurred during search with the successor function.\n"
                         "Please provide a different implementation of the successor function.\n"
                         "Keep the same function signature.\n")
            break
        state, parent = queue.pop() if depth_first else queue.popleft()
        name = key(state)
        if name in closed:
            continue
        closed[name] = parent
        try:
            reached = is_goal(state)
        except TimedOut:
            feedback += too_long("goal test")
            break
        if reached:
            path = [state]
            back = parent
            while back is not None:
                path.append(back)
                back = closed[key(back)]
            return {"path": path[::-1], "expansions": expansions, "generated": generated, "feedback": feedback}
        expansions += 1
        try:
            children = successors(state)
        except TimedOut:
            feedback += too_long("successor")
            break
        for child in children:
            queue.append((child, state))
            generated += 1
    return {"path": None, "expansions": expansions, "generated": generated, "feedback": feedback}


def too_long(which: str) -> str:
    """AutoToS's message for a function that ran past its time limit."""
    name = "goal test function" if which == "goal test" else "successor function"
    return (f"{name[0].upper()}{name[1:]} execution took too long.\n"
            f"Please provide a different implementation of the {name}.\n"
            "Keep the same function signature.\n")


KEYS = {"sorted": state_key, "plain": plain_key}


def checked_search(start: object, successors: Callable[[object], object], is_goal: Callable[[object], object],
                   check: Callable[[object, object], str | None] | None, timeout_s: float | None,
                   key: Callable[[object], str] = state_key, clock: Callable[[], float] = time.time) -> dict:
    """AutoToS's breadth-first search with checks (its successor soundness test): the input
    state must not change, and with ``check`` every successor must pass it. Returns ``found``
    and, when a check failed or a function ran too long, what happened (``kind`` and data)."""
    import copy

    started = clock()
    queue: deque[object] = deque([start])
    closed: set[str] = set()
    while queue:
        if timeout_s and clock() - started > timeout_s:
            return {"found": False, "kind": "search_timeout"}
        state = queue.popleft()
        name = key(state)
        if name in closed:
            continue
        closed.add(name)
        try:
            reached = is_goal(state)
        except TimedOut:
            return {"found": False, "kind": "goal_timeout"}
        if reached:
            return {"found": True}
        before = copy.deepcopy(state)
        try:
            children = successors(state)
        except TimedOut:
            return {"found": False, "kind": "successor_timeout"}
        if key(state) != key(before):
            return {"found": False, "kind": "changed", "before": before, "after": state}
        iterable_as_in_bfs(children)
        for child in children:
            if check is not None:
                broken = check(state, child)
                if broken:
                    return {"found": False, "kind": "invalid", "rule": broken, "state": state, "child": child}
            queue.append(child)
    return {"found": False}
