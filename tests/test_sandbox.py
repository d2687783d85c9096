"""Hostile model replies run in the sandbox: each one becomes a clear failure, nothing leaks out."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

from qplan.sandbox.jail import Sandbox, bwrap_path


@pytest.fixture(scope="module")
def box():
    try:
        bwrap_path()
    except Exception as exc:  # noqa: BLE001
        pytest.fail(f"bubblewrap is required (make install installs it): {exc}")
    with Sandbox() as sandbox:
        yield sandbox


def run(box, body: str, state=None, timeout_s: float = 1.0):
    code = "def successor_states(state):\n" + "".join(f"    {line}\n" for line in body.splitlines())
    loaded = box.load("successor", code, "successor")
    assert loaded.ok, loaded.data
    return box.call("successor", [state if state is not None else {"clear": ["a"]}], timeout_s, "list")


def test_plain_code_runs_and_types_survive_the_boundary(box):
    reply = run(box, "print('hi')\nreturn [{'on': [('a', 'b')], 's': {1}, 'x': None}]")
    from qplan.sandbox.codec import decode

    assert reply.ok and reply.data["printed"] == "hi\n"
    assert decode(reply.data["value"]) == [{"on": [("a", "b")], "s": {1}, "x": None}]
    assert box.isolation == "seccomp"


def test_importing_os_to_run_a_shell_or_fork_is_refused(box):
    for body in ("import os\nos.system('touch /tmp/x')\nreturn [os.fork()]",
                 "import subprocess\nreturn [subprocess.run(['true']).returncode]",
                 "import os\nreturn [os.fork()]"):
        reply = run(box, body)
        assert reply.status == "error" and reply.data["type"] in ("PermissionError", "OSError"), reply.data


def test_sockets_are_refused(box):
    reply = run(box, "import socket\nsocket.create_connection(('127.0.0.1', 22), timeout=1)\nreturn []")
    assert reply.status == "error" and "not permitted" in reply.data["message"]


def test_an_endless_loop_times_out_and_the_sandbox_keeps_working(box):
    started = time.monotonic()
    reply = run(box, "while True:\n    pass")
    assert reply.status == "timeout" and time.monotonic() - started < 5
    assert run(box, "return [1]").ok


def test_ten_gigabytes_is_a_memory_error(box):
    reply = run(box, "return [bytearray(10 * 1024 ** 3)]")
    assert reply.status == "error" and reply.data["type"] == "MemoryError"


def test_garbage_is_named(box):
    reply = run(box, "return [object()]")
    assert reply.status == "error" and reply.data["kind"] == "garbage" and "object" in reply.data["message"]


def test_writing_to_the_home_folder_has_no_effect_outside(box, tmp_path):
    marker = Path.home() / ".qplan" / "sandbox-was-here"
    reply = run(box, f"import os\nos.makedirs('{marker.parent}', exist_ok=True)\n"
                     f"open('{marker}', 'w').write('x')\nreturn []")
    assert reply.status == "error" and not marker.exists()


def test_environment_holds_no_keys(box, monkeypatch):
    monkeypatch.setenv("OPENAI_API_KEY", "sk-secret-for-test")
    with Sandbox() as fresh:  # started after the key is set in qplan's own environment
        loaded = fresh.load("successor", "def successor(s):\n    import os\n    return [dict(os.environ)]\n",
                            "successor")
        assert loaded.ok
        reply = fresh.call("successor", [{}], 1.0, "list")
    assert reply.ok and "sk-secret-for-test" not in str(reply.data["value"])


def test_a_child_that_would_outlive_the_call_is_never_made(box):
    reply = run(box, "import threading, os\npid = os.fork()\nreturn [pid]")
    assert reply.status == "error"
    # nothing left behind: the jail's process group holds only bubblewrap and the worker
    group = os.getpgid(box.pid)
    members = [p for p in os.listdir("/proc") if p.isdigit() and _group(int(p)) == group]
    assert len(members) <= 3, members


def _group(pid: int) -> int | None:
    try:
        return os.getpgid(pid)
    except OSError:
        return None


@pytest.mark.slow
def test_a_jail_killed_for_overrunning_comes_back_with_its_functions():
    with Sandbox() as box:
        box.load("successor", "def successor(s):\n    import signal\n    signal.signal(signal.SIGALRM, "
                 "signal.SIG_IGN)\n    while True: pass\n", "successor")
        reply = box.call("successor", [{}], 0.5, "list")
        assert reply.status == "jail" and reply.data["timed_out"]
        box.load("successor", "def successor(s):\n    return [s]\n", "successor")
        assert box.call("successor", [{"a": 1}], 1.0, "list").ok


def test_a_successor_that_returns_nothing_fails_where_autotos_iterates_it(box):
    """Not in qplan's worker: AutoToS's feedback names its own line (search.py:76 in its
    soundness test's bfs, unit_tests.py:17 in its completeness test) as "<string>"."""
    code = "def successor_states(state):\n    successors = [dict(state)]\n"  # forgot to return them
    goal = "def is_goal(state):\n    return False\n"
    assert box.load("successor", code, "successor").ok and box.load("goal", goal, "goal").ok
    searched = box.checked_search({"clear": ["a"]}, [], [], None, timeout_s=10)
    assert searched.data["kind"] == "exception" and searched.data["message"] == "'NoneType' object is not iterable"
    assert searched.data["formatted"] == ['  File "<string>", line 76, in bfs\n    for t in successors:\n']
    called = box.call("successor", [{"clear": ["a"]}], 1.0, "list")
    assert called.data["formatted"][0].startswith('  File "<string>", line 17, in completeness_check\n'
                                                  "    set_of_llm = set(map(state_representation, llm_successors))")
    assert "worker" not in "".join(searched.data["formatted"] + called.data["formatted"])
    made = run(box, "yield {'clear': []}\nyield {'clear': ['b']}")  # a generator is still a list of states
    from qplan.sandbox.codec import decode

    assert made.ok and decode(made.data["value"]) == [{"clear": []}, {"clear": ["b"]}]


@pytest.mark.parametrize("check, child, frame", [
    ("blocksworld", {"arm-empty": True, "clear": []}, ("line 132", "holding_block = state['holding']")),
    ("blocksworld", "not a state", ("line 131", "arm_empty = state['arm-empty']")),
    ("sokoban", {"at-player": [1, 1], "at-stone": [[2, 2]]}, ("line 44", "locations = set(t['at-stone'])")),
])
def test_a_malformed_successor_fails_in_the_complex_validation_at_autotos_line(box, check, child, frame):
    code = f"def successor_states(state, *grid):\n    return [{child!r}]\n"
    goal = "def is_goal(state, *grid):\n    return False\n"
    assert box.load("successor", code, "successor").ok and box.load("goal", goal, "goal").ok
    searched = box.checked_search({"at-player": [0, 0]}, [], [], check, timeout_s=10)
    assert searched.data["kind"] == "exception"
    where, line = frame
    assert searched.data["formatted"][0].startswith(f'  File "<string>", {where}, in validate_transition_complex\n'
                                                    f"    {line}\n")


def test_the_garbage_collector_waits_until_a_timed_call_returns(box):
    """A full collection over a long search's lists was seen to take 1.01 s here: inside a call
    it would count against AutoToS's 1 s limit, which is the model's function's alone."""
    reply = run(box, "import gc\nreturn [gc.isenabled()]")
    assert reply.ok and reply.data["value"] == [False]
    code = "def successor_states(state):\n    return [[1]]\n"
    goal = "def is_goal(state):\n    import gc\n    return state == [1] and gc.isenabled()\n"
    assert box.load("successor", code, "successor").ok and box.load("goal", goal, "goal").ok
    searched = box.search([0], [], [], timeout_s=10, call_timeout_s=1.0)
    assert searched.ok and searched.data["path"] is None  # the goal test never saw the collector on
