"""Helpers for the integrity corpus: qplan as a real process, the processes it leaves, and
the files it wrote."""

from __future__ import annotations

import os
import subprocess
import sys
import time
import uuid
from pathlib import Path

from tests.conftest import DOMAINS, ROOT

SECRET = "qplan-test-secret-7d1e2c9b44"


def env_for(home: Path, tag: str, **extra: str) -> dict[str, str]:
    env = dict(os.environ)
    env.update({"PYTHONPATH": str(ROOT), "QPLAN_HOME": str(home), "QPLAN_TEST_TAG": tag,
                "OPENAI_API_KEY": SECRET, "COLUMNS": "200"})
    env.update(extra)
    return env


def new_tag() -> str:
    return uuid.uuid4().hex


def spawn(args: list[str], home: Path, tag: str, cwd: Path | None = None) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "qplan", *args], env=env_for(home, tag), cwd=cwd or ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def tagged(tag: str) -> list[tuple[int, str]]:
    """Live processes (pid, command line) whose environment carries ``tag``: every descendant of
    a spawned qplan, however deep, reparented or not."""
    marker = f"QPLAN_TEST_TAG={tag}".encode()
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            environ = (entry / "environ").read_bytes()
            cmdline = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if marker in environ.split(b"\0"):
            found.append((int(entry.name), cmdline.strip()))
    return found


def wait_until(condition, limit_s: float = 120.0, step_s: float = 0.1) -> bool:
    end = time.monotonic() + limit_s
    while time.monotonic() < end:
        if condition():
            return True
        time.sleep(step_s)
    return condition()


def assert_no_process_left(tag: str) -> None:
    assert wait_until(lambda: not tagged(tag), 30), f"processes left behind: {tagged(tag)}"


def error_lines(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines() if line.startswith("qplan:")]


def assert_one_error_line(stderr: str, *needles: str) -> str:
    """Exactly one ``qplan:`` line, no traceback; returns it."""
    assert "Traceback" not in stderr, stderr
    lines = error_lines(stderr)
    assert len(lines) == 1, stderr
    for needle in needles:
        assert needle in lines[0], lines[0]
    return lines[0]


def files_holding(folders: list[Path], secret: str = SECRET) -> list[Path]:
    """Every file under ``folders`` whose bytes contain ``secret`` (SQLite WAL files included)."""
    out = []
    for folder in folders:
        for path in Path(folder).rglob("*"):
            if path.is_file() and secret.encode() in path.read_bytes():
                out.append(path)
    return out


def slow_problem(folder: Path, name: str = "zslow.pddl", blocks: int = 14) -> Path:
    """A Blocksworld problem blind A* does not finish in minutes: it keeps a run in flight."""
    names = [f"b{i}" for i in range(blocks)]
    init = " ".join(f"(ontable {n}) (clear {n})" for n in names) + " (handempty)"
    goal = " ".join(f"(on {names[i]} {names[i + 1]})" for i in range(blocks - 1))
    path = folder / name
    path.write_text(f"(define (problem {path.stem}) (:domain blocksworld) (:objects {' '.join(names)})"
                    f" (:init {init}) (:goal (and {goal})))\n")
    if not (folder / "domain.pddl").exists():
        (folder / "domain.pddl").write_text((DOMAINS / "blocksworld" / "domain.pddl").read_text())
    return path


def private_tmpfs_available() -> bool:
    """Whether a tiny tmpfs can be mounted in a private mount namespace (root and unshare): the
    mount is seen by that one process tree only and vanishes with it, so the machine is untouched."""
    import shutil

    if not shutil.which("unshare"):
        return False
    probe = subprocess.run(["unshare", "--mount", "--propagation", "private", "sh", "-c",
                            "mount -t tmpfs -o size=256k tmpfs /mnt"], capture_output=True)
    return probe.returncode == 0


def on_a_full_disk(disk: Path, commands: str, env: dict[str, str], fill_kb: int = 300) -> subprocess.CompletedProcess:
    """Run shell ``commands`` with a 256 kB tmpfs mounted at ``disk`` (filled by ``fill_kb`` kB
    after ``$SETUP`` ran), in a private mount namespace."""
    script = (f"mount -t tmpfs -o size=256k tmpfs '{disk}' && eval \"$SETUP\" && "
              f"head -c {fill_kb * 1000} /dev/zero > '{disk}/filler' 2>/dev/null; {commands}")
    return subprocess.run(["unshare", "--mount", "--propagation", "private", "sh", "-c", script],
                          capture_output=True, text=True, env=env, timeout=300)


# -- the CLI in-process, and what a bench wrote --------------------------------------------------

P1 = str(DOMAINS / "blocksworld" / "problems" / "p001.pddl")


def cli(*args):
    from typer.testing import CliRunner

    from qplan.cli.main import app

    return CliRunner().invoke(app, [str(a) for a in args])


def rows(out) -> list:
    from qplan.bench.results import iter_results

    return list(iter_results(out / "results.jsonl"))


def one_per_run(out, planned: int) -> None:
    from qplan.bench.keys import result_key

    found = rows(out)
    assert len(found) == planned, [r.problem for r in found]
    assert len({result_key(r) for r in found}) == planned
