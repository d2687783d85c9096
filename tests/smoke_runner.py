"""Runs benchmark scripts as fresh processes forked from one that has imported their heavy
third-party libraries once (litellm alone takes seconds of CPU to import).

Each script is still a process of its own, run as ``__main__`` from its file with its own
arguments, working directory, environment, stdout and stderr, and exit code: only the import
of libraries that hold no per-run state (no qplan module, no benchmark module) is shared.
``python tests/smoke_runner.py`` reads one JSON request a line on stdin and answers, on
stdout, a line with its exit code (null: killed at the request's timeout).
"""

from __future__ import annotations

import gc
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

# Imported here once (litellm about 5 CPU-seconds, pddlgym 1); neither reads the variables that
# differ between runs (QPLAN_*, TMPDIR, RAY_AUTH_TOKEN) at import time, and tempfile's cached
# folder is reset in each child. qplan and the benchmarks' own modules are never imported here.
PRELOAD = ("litellm", "pddlgym")


def preload() -> None:
    # As qplan.llm.providers.import_litellm does before importing litellm: no network price map.
    os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
    for name in PRELOAD:
        try:
            __import__(name)
        except Exception:  # noqa: BLE001 - absent or broken here: the script that needs it says so itself
            pass


def child(request: dict, base_path: list[str]) -> int:
    """In the forked process: become ``python SCRIPT ARGS`` and run it; the exit code."""
    import runpy
    import traceback

    os.setpgid(0, 0)  # its own group, so a timeout can end what it started too
    for fd, name, mode in ((0, os.devnull, os.O_RDONLY), (1, request["stdout"], os.O_WRONLY | os.O_CREAT | os.O_TRUNC),
                           (2, request["stderr"], os.O_WRONLY | os.O_CREAT | os.O_TRUNC)):
        opened = os.open(name, mode, 0o644)
        os.dup2(opened, fd)
        os.close(opened)
    os.chdir(request["cwd"])
    os.environ.clear()
    os.environ.update(request["env"])
    tempfile.tempdir = None  # read TMPDIR again
    if "multiprocessing.process" in sys.modules:  # the folder it started in, as spawned workers are told
        sys.modules["multiprocessing.process"].ORIGINAL_DIR = os.getcwd()
    script = request["script"]
    extra = [p for p in request["env"].get("PYTHONPATH", "").split(os.pathsep) if p]
    sys.path[:] = [str(Path(script).parent), *extra, *base_path]
    sys.argv[:] = [script, *request["args"]]
    try:
        runpy.run_path(script, run_name="__main__")
        code = 0
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
        if exc.code is not None and not isinstance(exc.code, int):
            print(exc.code, file=sys.stderr)
    except BaseException:
        traceback.print_exc()
        code = 1
    return code


def leave(code: int) -> None:
    """End the child as the interpreter's own exit would, short of tearing down every module.

    That teardown (several seconds in a process holding litellm, most of it copying the
    parent's pages it touches) frees memory and nothing else; what an exit does that a script
    can see is done here in the interpreter's order: joining its threads (and executors),
    atexit handlers (logging, weakref finalizers, Ray's shutdown), then the flushes.
    """
    import atexit
    import threading

    try:
        threading._shutdown()
        atexit._run_exitfuncs()
        sys.stdout.flush()
        sys.stderr.flush()
    finally:
        os._exit(code)


def wait(pid: int, timeout: float) -> int | None:
    """The child's exit code, or None after killing its process group when it outlasts ``timeout``."""
    import select

    with_fd = os.pidfd_open(pid)
    try:
        ready, _, _ = select.select([with_fd], [], [], timeout)
    finally:
        os.close(with_fd)
    if not ready:
        try:
            os.killpg(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    _, status = os.waitpid(pid, 0)
    return os.waitstatus_to_exitcode(status) if ready else None


def main() -> None:
    own = {str(Path(__file__).resolve().parent), *os.environ.get("PYTHONPATH", "").split(os.pathsep)}
    base_path = [p for p in sys.path if p and p not in own]
    preload()
    gc.freeze()  # the preloaded objects stay out of the children's collections (and their pages shared)
    for line in sys.stdin:
        request = json.loads(line)
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:
            code = 1
            try:
                code = child(request, base_path)
            finally:  # never back into this loop, whatever happened
                leave(code)
        try:
            os.setpgid(pid, pid)  # as the child does, whichever of the two runs first
        except OSError:
            pass
        code = wait(pid, request["timeout"])
        sys.stdout.write(json.dumps({"returncode": code}) + "\n")
        sys.stdout.flush()


class Runner:
    """The test side: one runner process, used for one script at a time."""

    def __init__(self, env: dict[str, str]):
        self.proc = subprocess.Popen([sys.executable, __file__], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=subprocess.DEVNULL, text=True, env=env)
        self.folder = Path(tempfile.mkdtemp(prefix="qplan-smoke-runner-"))

    def run(self, script: str, args: list[str], cwd: Path, env: dict[str, str], timeout: float
            ) -> subprocess.CompletedProcess:
        """As ``subprocess.run([python, script, *args], cwd, env, capture_output=True, text=True, timeout)``."""
        out, err = self.folder / "stdout", self.folder / "stderr"
        request = {"script": str(script), "args": [str(a) for a in args], "cwd": str(cwd), "env": env,
                   "stdout": str(out), "stderr": str(err), "timeout": timeout}
        self.proc.stdin.write(json.dumps(request) + "\n")
        self.proc.stdin.flush()
        answer = self.proc.stdout.readline()
        if not answer:
            raise RuntimeError(f"the smoke runner ended (exit {self.proc.wait()})")
        code = json.loads(answer)["returncode"]
        if code is None:
            raise subprocess.TimeoutExpired([script, *args], timeout)
        return subprocess.CompletedProcess([script, *args], code, out.read_text(), err.read_text())

    def close(self) -> None:
        self.proc.stdin.close()
        self.proc.wait(timeout=60)
        shutil.rmtree(self.folder, ignore_errors=True)


if __name__ == "__main__":
    main()
