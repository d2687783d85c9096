"""Run code a model wrote in a jailed process and talk to it in plain data.

The jail is bubblewrap (Debian's ``bubblewrap``, the sandbox Flatpak uses): new user, PID,
network, IPC, UTS and cgroup namespaces, every capability dropped, a read-only root made of
the Python installation only, a private size-limited tmpfs as the one writable place, an
empty environment, and ``--die-with-parent`` so the jail dies with qplan. Inside it the worker
(``worker.py``) adds a seccomp filter refusing new processes, program execution and sockets,
and runs each call under a wall-clock timer. Resource limits (address space, CPU seconds,
file size, open files, no core dumps) are set before bubblewrap starts and bind the whole jail.

qplan's side never executes the model's code: it sends JSON lines and reads JSON lines back,
with a deadline of its own on every reply. A jail that overruns a deadline, dies, or writes
something that is not a reply is killed (its whole process group) and a fresh one started the
next time it is needed; the caller gets a ``SandboxFailure`` reply it turns into feedback.
"""

from __future__ import annotations

import os
import resource
import select
import shutil
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from qplan.core.errors import MissingDependencyError
from qplan.sandbox import codec

HERE = Path(__file__).resolve().parent
INSIDE = "/qplan-sandbox"  # where the worker's files appear in the jail
GRACE_S = 2.0  # how long past a call's own time limit the jail may take to answer


@dataclass(frozen=True)
class Limits:
    """What one jail may use. ``memory_bytes`` is the address-space limit of the jail."""

    memory_bytes: int = 2 << 30
    cpu_s: int = 900
    file_bytes: int = 16 << 20
    tmp_bytes: int = 32 << 20
    open_files: int = 64
    start_timeout_s: float = 20.0


@dataclass
class Reply:
    """A worker's reply, or a failure of the jail itself (``status`` = ``jail``)."""

    status: str
    data: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status == "ok"


def bwrap_path() -> str:
    found = shutil.which("bwrap")
    if not found:
        raise MissingDependencyError("running model-written code needs bubblewrap (the bwrap command): "
                                     "apt-get install bubblewrap (make install does it)")
    return found


def _seccomp_module() -> Path | None:
    try:
        import importlib.util

        spec = importlib.util.find_spec("pyseccomp")
    except (ImportError, ValueError):
        return None
    return Path(spec.origin) if spec and spec.origin else None


def command(limits: Limits) -> list[str]:
    """The bubblewrap command line that starts a worker."""
    prefix = Path(sys.base_prefix).resolve()
    python = Path(sys.executable).resolve()
    if not python.is_relative_to(prefix):
        python = prefix / "bin" / f"python{sys.version_info.major}.{sys.version_info.minor}"
    cmd = [bwrap_path(), "--unshare-all", "--die-with-parent", "--new-session", "--cap-drop", "ALL",
           "--clearenv", "--setenv", "PATH", "/usr/bin:/bin", "--setenv", "HOME", "/tmp",
           "--setenv", "PYTHONHASHSEED", "0", "--setenv", "LANG", "C.UTF-8"]
    for system in ("/usr", "/bin", "/sbin", "/lib", "/lib64", "/etc/ld.so.cache"):
        if os.path.exists(system):
            cmd += ["--ro-bind", system, system]
    if not str(prefix).startswith("/usr/"):
        cmd += ["--ro-bind", str(prefix), str(prefix)]
    for name in ("worker.py", "codec.py", "search.py", "checks.py"):
        cmd += ["--ro-bind", str(HERE / name), f"{INSIDE}/{name}"]
    seccomp = _seccomp_module()
    if seccomp is not None:
        cmd += ["--ro-bind", str(seccomp), f"{INSIDE}/pyseccomp.py"]
    cmd += ["--proc", "/proc", "--dev", "/dev", "--size", str(limits.tmp_bytes), "--tmpfs", "/tmp",
            "--remount-ro", "/", "--chdir", "/tmp",
            str(python), "-I", "-S", "-B", f"{INSIDE}/worker.py"]
    return cmd


def _set_limits(limits: Limits):
    def apply() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (limits.memory_bytes, limits.memory_bytes))
        resource.setrlimit(resource.RLIMIT_CPU, (limits.cpu_s, limits.cpu_s + 5))
        resource.setrlimit(resource.RLIMIT_FSIZE, (limits.file_bytes, limits.file_bytes))
        resource.setrlimit(resource.RLIMIT_NOFILE, (limits.open_files, limits.open_files))
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
    return apply


class Sandbox:
    """One jailed worker, restarted on demand; use as a context manager (``close`` kills it).

    ``load`` remembers the code of each role so a jail that had to be killed is brought back
    with the same functions before the next call.
    """

    def __init__(self, limits: Limits | None = None):
        self.limits = limits or Limits()
        self._proc: subprocess.Popen | None = None
        self._buffer = b""
        self._loaded: dict[str, dict] = {}
        self._lock = threading.Lock()
        self.isolation = ""
        self.restarts = 0

    def __enter__(self) -> Sandbox:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- the jail's life -------------------------------------------------
    def _start(self) -> None:
        self._proc = subprocess.Popen(command(self.limits), stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                      stderr=subprocess.DEVNULL, preexec_fn=_set_limits(self.limits),
                                      start_new_session=True, close_fds=True)
        self._buffer = b""
        ready = self._read(self.limits.start_timeout_s)
        if ready is None or ready.get("status") != "ready":
            self._kill()
            raise MissingDependencyError("the sandbox for model-written code did not start (bubblewrap "
                                         "could not create its namespaces here)")
        self.isolation = str(ready.get("isolation", ""))
        for request in self._loaded.values():
            self._exchange(request, self.limits.start_timeout_s)

    def _kill(self) -> None:
        proc, self._proc = self._proc, None
        if proc is None:
            return
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
        for stream in (proc.stdin, proc.stdout):
            try:
                stream.close()
            except OSError:
                pass
        proc.wait()

    def close(self) -> None:
        with self._lock:
            self._kill()

    @property
    def pid(self) -> int | None:
        return None if self._proc is None else self._proc.pid

    # -- requests ----------------------------------------------------------
    def _read(self, timeout_s: float) -> dict | None:
        deadline = time.monotonic() + timeout_s
        out = self._proc.stdout
        while b"\n" not in self._buffer:
            left = deadline - time.monotonic()
            if left <= 0:
                return None
            ready, _, _ = select.select([out], [], [], left)
            if not ready:
                return None
            chunk = os.read(out.fileno(), 1 << 20)
            if not chunk:
                return None
            self._buffer += chunk
            if len(self._buffer) > 512 << 20:
                return None
        line, _, self._buffer = self._buffer.partition(b"\n")
        try:
            reply = codec.loads(line.decode("utf-8"))
        except ValueError:
            return None
        return reply if isinstance(reply, dict) else None

    def _exchange(self, request: dict, timeout_s: float) -> dict | None:
        try:
            self._proc.stdin.write((codec.dumps(request) + "\n").encode("utf-8"))
            self._proc.stdin.flush()
        except (BrokenPipeError, OSError):
            return None
        return self._read(timeout_s)

    def request(self, request: dict, timeout_s: float) -> Reply:
        """Send one request; a jail that does not answer within ``timeout_s`` + grace is killed."""
        with self._lock:
            if self._proc is None or self._proc.poll() is not None:
                self._kill()
                self._start()
            reply = self._exchange(request, timeout_s + GRACE_S)
            if reply is None:
                code = self._proc.poll()
                self._kill()
                self.restarts += 1
                why = "did not answer in time" if code is None else f"ended (exit status {code})"
                return Reply("jail", {"message": f"the sandboxed code {why}", "timed_out": code is None})
            return Reply(str(reply.get("status")), reply)

    def load(self, role: str, code: str, keyword: str, timeout_s: float = 5.0) -> Reply:
        request = {"op": "load", "role": role, "code": code, "keyword": keyword, "timeout": timeout_s}
        reply = self.request(request, timeout_s)
        if reply.ok:
            self._loaded[role] = request
        else:
            self._loaded.pop(role, None)
        return reply

    def call(self, role: str, args: list, timeout_s: float = 1.0, want: str | None = None) -> Reply:
        """Call the loaded ``role`` function on ``args`` (plain data); ``want`` = "list" or "truth"."""
        request = {"op": "call", "role": role, "args": [codec.encode(a) for a in args], "timeout": timeout_s,
                   "want": want}
        return self.request(request, timeout_s)

    def checked_search(self, start, successor_args: list, goal_args: list, check: str | None,
                       timeout_s: float, call_timeout_s: float = 1.0, identity: str = "sorted") -> Reply:
        """AutoToS's checked breadth-first search (qplan.sandbox.search.checked_search) in the jail;
        ``check`` names a rule of qplan.sandbox.checks."""
        request = {"op": "checked", "start": codec.encode(start),
                   "successor_args": [codec.encode(a) for a in successor_args],
                   "goal_args": [codec.encode(a) for a in goal_args], "check": check, "timeout": timeout_s,
                   "call_timeout": call_timeout_s, "identity": identity}
        return self.request(request, timeout_s + call_timeout_s)

    def search(self, start, successor_args: list, goal_args: list, depth_first: bool = False,
               timeout_s: float | None = None, call_timeout_s: float = 1.0, deadline_s: float = 3600.0,
               identity: str = "sorted") -> Reply:
        """Search from ``start`` over the loaded functions inside the jail (no round trip per call);
        ``identity`` names how states are compared (qplan.sandbox.search.KEYS)."""
        request = {"op": "search", "start": codec.encode(start),
                   "successor_args": [codec.encode(a) for a in successor_args],
                   "goal_args": [codec.encode(a) for a in goal_args], "depth_first": depth_first,
                   "timeout": timeout_s, "call_timeout": call_timeout_s, "identity": identity}
        return self.request(request, (timeout_s or deadline_s) + call_timeout_s)
