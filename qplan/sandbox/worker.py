"""The process inside the jail that holds a model's code and answers calls to it.

Run by qplan.sandbox.jail as ``python -I -S worker.py`` inside bubblewrap; it imports only the
standard library (and pyseccomp, bound read-only next to it). Requests and replies are JSON
lines on a private pair of file descriptors; the model's code sees /dev/null as stdin,
stdout and stderr, and what it prints through ``print`` is captured and returned.

Before any model code runs the worker narrows itself further: a seccomp filter refuses new
processes, program execution and sockets, so a reply that forks, runs a shell or opens a
connection gets an error from the kernel and nothing else happens.
"""

from __future__ import annotations

import gc
import io
import os
import re
import signal
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import checks  # noqa: E402
import codec  # noqa: E402  (the jail's copy of qplan/sandbox/codec.py)
import search as model_search  # noqa: E402

MAX_PRINTED = 1 << 20


def _private_channels() -> tuple[io.TextIOWrapper, io.TextIOWrapper]:
    """Move the request and reply pipes off fds 0 and 1, and point 0, 1, 2 at /dev/null."""
    requests = os.fdopen(os.dup(0), "r", encoding="utf-8")
    replies = os.fdopen(os.dup(1), "w", encoding="utf-8")
    null = os.open(os.devnull, os.O_RDWR)
    for fd in (0, 1, 2):
        os.dup2(null, fd)
    os.close(null)
    sys.stdin = open(os.devnull)
    sys.stdout = sys.stderr = open(os.devnull, "w")
    return requests, replies


def _deny_processes_and_sockets() -> str:
    """Install the seccomp filter; returns what was installed (for the ready message)."""
    try:
        import errno

        import pyseccomp as seccomp
    except Exception as exc:  # the jail still isolates, but say so
        return f"no seccomp ({type(exc).__name__}: {exc})"
    clone_thread = 0x00010000
    rules = seccomp.SyscallFilter(defaction=seccomp.ALLOW)
    for name in ("fork", "vfork", "execve", "execveat", "socket", "socketpair", "ptrace"):
        rules.add_rule(seccomp.ERRNO(errno.EPERM), name)
    # clone without CLONE_THREAD makes a process; threads stay allowed.
    rules.add_rule(seccomp.ERRNO(errno.EPERM), "clone", seccomp.Arg(0, seccomp.MASKED_EQ, clone_thread, 0))
    # clone3 passes its flags in memory a filter cannot read: refuse it so libc falls back to clone.
    rules.add_rule(seccomp.ERRNO(errno.ENOSYS), "clone3")
    rules.load()
    return "seccomp"


class _Timer:
    """A per-call wall-clock limit: SIGALRM raises TimedOut in the model's code.

    The cyclic garbage collector is off during a timed call. A search's open and closed lists
    hold millions of objects, and a full collection over them can take more than a second: had
    it run inside a call (where an allocation triggers it), the call would be charged with it
    and cut at AutoToS's 1 s limit, at random. The collection runs at the next allocation after
    the call instead (the recorded AutoToS run 005653 reproduces only so: docs/autotos.md)."""

    def __init__(self) -> None:
        signal.signal(signal.SIGALRM, self._fire)

    @staticmethod
    def _fire(signum, frame):  # noqa: ARG004
        raise model_search.TimedOut()

    def __call__(self, seconds: float | None, fn, *args):
        collecting = gc.isenabled()
        gc.disable()
        try:
            if seconds:
                signal.setitimer(signal.ITIMER_REAL, seconds)
            try:
                return fn(*args)
            finally:
                if seconds:
                    signal.setitimer(signal.ITIMER_REAL, 0)
        finally:
            if collecting:  # after the timer is off: a late alarm cannot leave the collector off
                gc.enable()


def _last_frame(exc: BaseException) -> dict:
    return {"formatted": model_search.frame_text(exc), "message": str(exc), "type": type(exc).__name__}


# The names a model's code could use without importing them in AutoToS, whose loader runs it
# with its own module's globals.
def _namespace() -> dict:
    import _thread
    import json
    import logging
    import threading
    from time import sleep

    def exit_after(_seconds):
        return lambda fn: fn  # the worker's timer does the timing

    return {"__builtins__": __builtins__, "__name__": "model_code", "re": re, "json": json,
            "logging": logging, "sys": sys, "threading": threading, "thread": _thread, "sleep": sleep,
            "exit_after": exit_after}


_DEF = re.compile(r"def\s+([a-zA-Z_][a-zA-Z0-9_]*)\s*\(.*\):")


class Worker:
    def __init__(self) -> None:
        self.functions: dict[str, object] = {}
        self.timer = _Timer()
        self.printed = io.StringIO()
        self.quiet = sys.stdout  # /dev/null, kept open between calls

    def capture(self):
        self.printed = io.StringIO()
        sys.stdout = self.printed

    def release(self) -> str:
        sys.stdout = self.quiet
        text = self.printed.getvalue()
        return text[:MAX_PRINTED]

    def load(self, request: dict) -> dict:
        code, keyword, role = request["code"], request["keyword"], request["role"]
        self.functions.pop(role, None)
        try:
            compiled = compile(code, "<string>", "exec")
        except SyntaxError as exc:
            return {"status": "syntax_error", "message": str(exc)}
        except (ValueError, RecursionError, MemoryError) as exc:
            return {"status": "syntax_error", "message": f"{type(exc).__name__}: {exc}"}
        namespace = _namespace()
        self.capture()
        try:
            self.timer(request.get("timeout"), exec, compiled, namespace)
        except model_search.TimedOut:
            return {"status": "error", "message": "defining the function took too long", "printed": self.release()}
        except BaseException as exc:  # noqa: BLE001  (the model's code may raise anything)
            if isinstance(exc, SystemExit):
                return {"status": "error", "message": "the code called exit()", "printed": self.release()}
            return {"status": "error", "message": f"{type(exc).__name__}: {exc}", "printed": self.release()}
        printed = self.release()
        for name in _DEF.findall(code):
            if keyword.lower() in name.lower():
                function = namespace.get(name)
                if callable(function):
                    self.functions[role] = function
                    return {"status": "ok", "name": name, "printed": printed}
                break
        return {"status": "missing", "printed": printed}

    def call(self, request: dict) -> dict:
        function = self.functions.get(request["role"])
        if function is None:
            return {"status": "error", "kind": "missing", "message": f"no {request['role']} function is loaded"}
        args = [codec.decode(a) for a in request["args"]]
        self.capture()
        try:
            value = self.timer(request.get("timeout"), self._invoke, function, args, request.get("want"))
        except model_search.TimedOut:
            return {"status": "timeout", "printed": self.release()}
        except SystemExit:
            return {"status": "error", "kind": "exit", "message": "the function called exit()",
                    "printed": self.release()}
        except BaseException as exc:  # noqa: BLE001
            return {"status": "error", "kind": "exception", **_last_frame(exc), "printed": self.release(),
                    **_after(args)}
        printed = self.release()
        try:
            return {"status": "ok", "value": codec.encode(value), "args_after": [codec.encode(a) for a in args],
                    "printed": printed}
        except (codec.NotData, RecursionError) as exc:
            return {"status": "error", "kind": "garbage", "message": str(exc), "printed": printed}

    @staticmethod
    def _invoke(function, args, want):
        value = function(*args)
        # AutoToS iterates over successors and tests a goal's truth: both inside the time limit.
        if want == "list" and not isinstance(value, list) and not isinstance(value, dict):
            value = model_search.listed_as_in_completeness(value)
        elif want == "truth":
            value = bool(value)
        return value

    def checked(self, request: dict) -> dict:
        """AutoToS's checked search of its soundness test, inside the jail."""
        successor, goal = self.functions.get("successor"), self.functions.get("goal")
        if successor is None or goal is None:
            return {"status": "error", "kind": "missing", "message": "both functions must be loaded"}
        extra = [codec.decode(a) for a in request.get("successor_args", [])]
        goal_extra = [codec.decode(a) for a in request.get("goal_args", [])]
        limit = request.get("call_timeout")
        check = checks.CHECKS.get(request.get("check") or "")
        self.capture()
        try:
            found = model_search.checked_search(
                codec.decode(request["start"]),
                lambda state: self.timer(limit, lambda: list_of(successor(state, *extra))),
                lambda state: self.timer(limit, lambda: bool(goal(state, *goal_extra))),
                check, request.get("timeout"), key=model_search.KEYS[request.get("identity", "sorted")])
        except model_search.TimedOut:
            return {"status": "timeout", "printed": self.release()}
        except BaseException as exc:  # noqa: BLE001
            return {"status": "error", "kind": "exception", **_last_frame(exc), "printed": self.release()}
        printed = self.release()
        try:
            encoded = {k: (codec.encode(v) if k in ("before", "after", "state", "child") else v)
                       for k, v in found.items()}
        except (codec.NotData, RecursionError) as exc:
            return {"status": "error", "kind": "garbage", "message": str(exc), "printed": printed}
        return {"status": "ok", **encoded, "printed": printed}

    def search(self, request: dict) -> dict:
        successor, goal = self.functions.get("successor"), self.functions.get("goal")
        if successor is None or goal is None:
            return {"status": "error", "kind": "missing", "message": "both functions must be loaded"}
        extra = [codec.decode(a) for a in request.get("successor_args", [])]
        goal_extra = [codec.decode(a) for a in request.get("goal_args", [])]
        limit = request.get("call_timeout")

        def successors(state):
            return self.timer(limit, lambda: list_of(successor(state, *extra)))

        def is_goal(state):
            return self.timer(limit, lambda: bool(goal(state, *goal_extra)))

        self.capture()
        try:
            found = model_search.search(codec.decode(request["start"]), successors, is_goal,
                                        depth_first=request.get("depth_first", False),
                                        timeout_s=request.get("timeout"),
                                        key=model_search.KEYS[request.get("identity", "sorted")])
        except model_search.TimedOut:
            return {"status": "timeout", "printed": self.release()}
        except BaseException as exc:  # noqa: BLE001
            return {"status": "error", "kind": "exception", **_last_frame(exc), "printed": self.release()}
        printed = self.release()
        try:
            path = None if found["path"] is None else [codec.encode(s) for s in found["path"]]
        except (codec.NotData, RecursionError) as exc:
            return {"status": "error", "kind": "garbage", "message": str(exc), "printed": printed}
        return {"status": "ok", "path": path, "expansions": found["expansions"], "generated": found["generated"],
                "feedback": found["feedback"], "printed": printed}


def _after(args) -> dict:
    """The arguments as the failed call left them, when they are still plain data."""
    try:
        return {"args_after": [codec.encode(a) for a in args]}
    except (codec.NotData, RecursionError):
        return {}


def list_of(value):
    """A generator's successors as a list (inside the call's time limit); a value that is no
    iterable at all is left to fail where AutoToS iterates it (model_search.iterable_as_in_bfs)."""
    if isinstance(value, list) or isinstance(value, dict):
        return value
    try:
        iter(value)
    except TypeError:
        return value
    return list(value)


def main() -> None:
    requests, replies = _private_channels()
    isolation = _deny_processes_and_sockets()
    worker = Worker()
    replies.write(codec.dumps({"status": "ready", "isolation": isolation}) + "\n")
    replies.flush()
    handlers = {"load": worker.load, "call": worker.call, "search": worker.search, "checked": worker.checked,
                "ping": lambda request: {"status": "ok"}}
    for line in requests:
        try:
            request = codec.loads(line)
            reply = handlers[request["op"]](request)
        except BaseException as exc:  # noqa: BLE001  (a reply must always go back)
            reply = {"status": "error", "kind": "worker", "message": f"{type(exc).__name__}: {exc}"}
        sys.setrecursionlimit(1000)
        replies.write(codec.dumps(reply) + "\n")
        replies.flush()


if __name__ == "__main__":
    main()
