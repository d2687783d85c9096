"""Fault injection against the guarantees docs/bench.md makes: each case breaks something on
purpose (a process killed, a line cut in half, a damaged cache, a full disk, a hostile run
folder, ...) and checks that the promise holds. One line per case, totals at the end.

    python benchmarks/fault_injection.py            # every case (a few minutes)
    python benchmarks/fault_injection.py --smoke    # the quick ones (no slow benches, no signals)
    python benchmarks/fault_injection.py -k lock    # the cases whose name holds 'lock'

qplan runs as a real process for the cases about signals, locks and leftover processes, and
in this process (typer's test runner) for the rest. Model faults come from a real
OpenAI-compatible server on 127.0.0.1 (tests/fault_server.py). The Ray cases are not here.
Exit code 1 when a case fails.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import ROOT, options, record  # noqa: E402

from tests.bench_helpers import problem_folder  # noqa: E402
from tests.fault_server import FaultServer  # noqa: E402
from tests.integrity_helpers import (  # noqa: E402
    SECRET,
    env_for,
    files_holding,
    new_tag,
    on_a_full_disk,
    private_tmpfs_available,
    slow_problem,
    spawn,
    tagged,
    wait_until,
)

DOMAINS = ROOT / "qplan" / "data" / "domains"


@dataclass
class Case:
    name: str
    guarantee: str  # the sentence of docs/bench.md (or the issue) it checks
    check: Callable[[Path], str]
    smoke: bool = True


class Skip(Exception):
    """The case cannot run here (a missing tool); said, not counted as passed."""


def cli(*args) -> object:
    from typer.testing import CliRunner

    from qplan.cli.main import app

    return CliRunner().invoke(app, [str(a) for a in args])


def one_line(stderr: str, *words: str) -> str:
    lines = [line for line in stderr.splitlines() if line.startswith("qplan:")]
    assert "Traceback" not in stderr, stderr[-300:]
    assert len(lines) == 1, f"{len(lines)} qplan: lines: {stderr[-300:]}"
    for word in words:
        assert word in lines[0], f"{word!r} not in {lines[0]!r}"
    return lines[0]


def rows(out: Path) -> list[dict]:
    path = out / "results.jsonl"
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()] if path.exists() else []


def keys(out: Path) -> set:
    return {(r["planner"], r.get("model"), r["seed"], r.get("problem_sha256")) for r in rows(out)}


def spawn_bench(args: list[str], home: Path, tag: str) -> subprocess.Popen:
    """qplan as a real process that takes Ctrl-C even when this script runs in the background
    (a shell starts background jobs with SIGINT ignored, and children inherit that)."""
    return subprocess.Popen([sys.executable, "-m", "qplan", *args], env=env_for(home, tag), cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def slow_bench(work: Path) -> tuple[Path, list[str]]:
    folder = problem_folder(work, count=3)
    slow_problem(folder, "zslow1.pddl")
    slow_problem(folder, "zslow2.pddl")
    out = work / "run"
    return out, ["bench", str(folder), "--planner", "classical:astar-blind", "--budget", "100000000",
                 "--jobs", "2", "--deadline", "20", "--out", str(out)]


def wait_for_runs(out: Path, count: int, tag: str) -> None:
    assert wait_until(lambda: len(rows(out)) >= count, 240), f"fewer than {count} rows: {tagged(tag)}"
    assert wait_until(lambda: sum("downward" in cmd for _, cmd in tagged(tag)) >= 1, 60), "no Fast Downward running"


# -- one bench per folder ----------------------------------------------------------------------

def lock_refuses_a_second_bench(work: Path) -> str:
    out, args = slow_bench(work)
    tag = new_tag()
    proc = spawn(args, work / "home", tag)
    try:
        wait_for_runs(out, 3, tag)
        second = cli(*args)
        assert second.exit_code == 2, second.exit_code
        one_line(second.stderr, "in use by another qplan bench", f"process {proc.pid}")
        dry = cli(*args, "--dry-run")
        assert dry.exit_code == 0, f"--dry-run took the lock: {dry.stderr}"
        proc.kill()
        proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert wait_until(lambda: not tagged(tag), 30), f"left running after kill -9: {tagged(tag)}"
    return f"second bench refused naming pid {proc.pid}; --dry-run ran; nothing left after kill -9"


def kill_9_then_resume(work: Path) -> str:
    out, args = slow_bench(work)
    tag = new_tag()
    proc = spawn(args, work / "home", tag)
    try:
        wait_for_runs(out, 3, tag)
        proc.kill()
        proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    kept = len(rows(out))
    leftovers = [p.name for p in (out / "traces").glob("*.tmp")]
    assert not leftovers, f"half-written traces: {leftovers}"
    tag2 = new_tag()
    resumed = spawn(args, work / "home", tag2)
    _, stderr = resumed.communicate(timeout=600)
    assert resumed.returncode == 1, f"exit {resumed.returncode}: {stderr[-300:]}"  # two runs end at --deadline
    one_line(stderr, "2 runs ended in an infrastructure error")
    assert len(rows(out)) == 5 and len(keys(out)) == 5, f"{len(rows(out))} rows for 5 runs"
    assert wait_until(lambda: not tagged(tag2), 30), f"left running: {tagged(tag2)}"
    return f"{kept} rows kept by kill -9, the stale lock did not block, resume: 5 rows for 5 runs"


def sigterm_and_sigint(work: Path) -> str:
    seen = []
    for sig, code in ((signal.SIGTERM, 143), (signal.SIGINT, 130)):
        sub = work / sig.name
        sub.mkdir()
        out, args = slow_bench(sub)
        tag = new_tag()
        proc = spawn_bench(args, sub / "home", tag)
        try:
            wait_for_runs(out, 3, tag)
            proc.send_signal(sig)
            _, stderr = proc.communicate(timeout=120)
        finally:
            if proc.poll() is None:
                proc.kill()
        assert proc.returncode == code, f"{sig.name}: exit {proc.returncode}: {stderr[-300:]}"
        line = one_line(stderr, "rerun the same command to resume")
        found = re.search(r"(\d+) finished runs? kept", line)
        assert found, line
        kept = int(found.group(1))
        assert kept == len(rows(out)), f"{sig.name}: says {kept} kept, {len(rows(out))} rows"
        assert json.loads((out / "run.json").read_text())["sessions"][-1]["ended"], "run.json not ended"
        assert wait_until(lambda tag=tag: not tagged(tag), 30), f"left running: {tagged(tag)}"
        seen.append(f"{sig.name} exit {code}, {kept} kept")
    return "; ".join(seen) + "; run.json ended, nothing left running"


# -- one result per run ------------------------------------------------------------------------

def duplicates_collapse(work: Path) -> str:
    folder = problem_folder(work, count=2)
    out = work / "run"
    p1 = folder / "p001.pddl"
    done = cli("bench", p1, f"{folder}/./p001.pddl", folder, "--planner", "bfs,bfs", "--seeds", "1,1",
               "--out", out)
    assert done.exit_code == 0, done.stderr
    assert len(rows(out)) == 2 and len(keys(out)) == 2, f"{len(rows(out))} rows"
    again = cli("bench", folder, "--planner", "bfs", "--seeds", "1", "--out", out)
    assert again.exit_code == 0 and "nothing left to run" in again.stdout, again.stdout
    return "5 ways of naming 2 problems x 2 seeds x 2 planner names: 2 runs; a rerun runs nothing"


def cut_lines(work: Path) -> str:
    folder = problem_folder(work, count=3)
    out = work / "run"
    args = ["bench", folder, "--planner", "bfs", "--out", out]
    assert cli(*args).exit_code == 0
    path = out / "results.jsonl"
    lines = path.read_text().splitlines(keepends=True)
    path.write_text("".join(lines[:2]) + lines[2][: len(lines[2]) // 2])  # a crash mid-write
    resumed = cli(*args)
    assert resumed.exit_code == 0, resumed.stderr
    assert len(rows(out)) == 3 and len(keys(out)) == 3, f"{len(rows(out))} rows after the cut line"
    text = path.read_text()
    path.write_text(text.rstrip("\n"))  # complete, newline lost
    again = cli(*args)
    assert again.exit_code == 0 and "nothing left to run" in again.stdout, again.stdout
    assert path.read_text().endswith("\n") and len(rows(out)) == 3
    return "half a line dropped and rerun; a whole line without newline kept: 3 rows for 3 runs"


# -- settings are judged from the results ------------------------------------------------------

def settings_from_rows(work: Path) -> str:
    folder = problem_folder(work, count=1)
    out = work / "run"
    assert cli("bench", folder, "--planner", "bfs", "--out", out).exit_code == 0
    (out / "run.json").unlink()
    other = cli("bench", folder, "--planner", "bfs", "--budget", "7", "--out", out)
    assert other.exit_code == 2, other.exit_code
    one_line(other.stderr, "budget")
    return "a resume with another budget refused with run.json deleted"


# -- retries and infrastructure errors ---------------------------------------------------------

def server_errors_are_retried_on_resume(work: Path) -> str:
    os.environ["OPENAI_API_KEY"] = SECRET
    folder = problem_folder(work, count=2)
    out = work / "run"
    args = ["bench", folder, "--planner", "boomerang", "--model", "openai/m", "--out", out, "--deadline", "30",
            "--timeout", "5"]
    with FaultServer("500") as server:
        failed = cli(*args, "--api-base", server.url)
        assert failed.exit_code == 1, failed.exit_code
        one_line(failed.stderr, "2 runs ended in an infrastructure error", "rerun")
        server.mode = "ok"
        fixed = cli(*args, "--api-base", server.url)
        assert fixed.exit_code == 0, fixed.stderr
    latest = {}
    for row in rows(out):
        latest[(row["problem"], row["seed"])] = row
    modes = sorted({str(r["failure_mode"]) for r in latest.values()})
    assert not set(modes) & {"infrastructure", "auth", "deadline"}, modes
    return f"500s: exit 1 with one line; the rerun ran both again (now {', '.join(modes)})"


def a_401_stops_the_bench(work: Path) -> str:
    os.environ["OPENAI_API_KEY"] = SECRET
    folder = problem_folder(work, count=3)
    with FaultServer("401") as server:
        done = cli("bench", folder, "--planner", "boomerang", "--model", "openai/m", "--api-base", server.url,
                   "--out", work / "run")
        requests = server.requests
    assert done.exit_code == 2, done.exit_code
    assert requests == 1, f"{requests} requests after a 401"
    return "exit 2 after one request"


# -- no key is stored ----------------------------------------------------------------------------

def no_key_in_any_file(work: Path) -> str:
    os.environ["OPENAI_API_KEY"] = SECRET
    password, token = "s3cretPWxyz", "tok9f8e7d6c5b"
    folder = problem_folder(work, count=1)
    out = work / "run"
    with FaultServer("echo") as server:
        server.echo = SECRET
        base = server.url.replace("http://", f"http://alice:{password}@") + f"?key={token}"
        done = cli("bench", folder, "--planner", "boomerang", "--model", "openai/m", "--api-base", base,
                   "--out", out)
        assert done.exit_code == 0, done.stderr
    report = cli("report", out, "--html", work / "r.html", "--graphs", work / "g")
    assert report.exit_code == 0, report.stderr
    home = Path(os.environ["QPLAN_HOME"])
    found = [p for secret in (SECRET, password, token) for p in files_holding([out, home, work / "g"], secret)]
    found += [work / "r.html"] if any(s in (work / "r.html").read_text() for s in (SECRET, password, token)) else []
    assert not found, f"secrets in {found}"
    return "an echoed key, a URL password and a key= parameter: in no result, trace, run.json, cache or report"


# -- user-side problems are usage errors ----------------------------------------------------------

def usage_errors(work: Path) -> str:
    folder = problem_folder(work, count=1)
    checked = []
    home = Path(os.environ["QPLAN_HOME"])
    (home / "llm.sqlite3").write_bytes(b"garbage" * 1000)
    damaged = cli("llm", "log")
    assert damaged.exit_code == 2
    one_line(damaged.stderr, "llm.sqlite3", "move it away")
    (home / "llm.sqlite3").unlink()
    checked.append("damaged cache")
    afile = work / "afile"
    afile.write_text("x")
    as_file = cli("bench", folder, "--planner", "bfs", "--out", afile)
    assert as_file.exit_code == 2
    one_line(as_file.stderr)
    checked.append("--out a file")
    out = work / "run"
    assert cli("bench", folder, "--planner", "bfs", "--out", out).exit_code == 0
    for bad in ("[1, 2]", '{"sessions": 5}'):
        (out / "run.json").write_text(bad)
        for args in (["bench", folder, "--planner", "bfs", "--out", out], ["report", out, "--html", work / "x.html"]):
            result = cli(*args)
            assert result.exit_code == 2, (args[0], bad, result.exit_code, result.stderr[-200:])
            one_line(result.stderr)
    checked.append("run.json not a manifest (bench and report)")
    trace = next((out / "traces").iterdir())
    data = json.loads(trace.read_text())
    data["events"] = [{"kind": "query", "wmq_after": -5}]
    trace.write_text(json.dumps(data))
    tampered = cli("replay", trace)
    assert tampered.exit_code == 2
    one_line(tampered.stderr)
    checked.append("tampered trace")
    malformed = problem_folder(work / "m", count=1)
    (malformed / "p002.pddl").write_text("(define (problem p2) (:domain blocksworld)")
    bad = cli("bench", malformed, "--planner", "bfs", "--out", work / "m" / "run")
    assert bad.exit_code == 2 and not (work / "m" / "run").exists(), bad.stderr
    one_line(bad.stderr, "p002.pddl")
    checked.append("malformed problem (nothing left behind)")
    return ", ".join(checked) + ": one line, exit 2 each"


def full_disks(work: Path) -> str:
    if not private_tmpfs_available():
        raise Skip("needs root and unshare to mount a private tmpfs")
    disk = work / "disk"
    disk.mkdir()
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin", "HOME": str(work), "QPLAN_HOME": str(disk / "home"),
           "SETUP": "true"}
    folder = problem_folder(work, count=1)
    done = on_a_full_disk(disk, f"'{sys.executable}' -m qplan bench '{folder}' --planner bfs --out '{disk}/run'; "
                                f"echo rc=$?", env, fill_kb=256)
    assert "rc=2" in done.stdout, done.stdout + done.stderr[-300:]
    one_line(done.stderr)
    out = work / "run"
    assert cli("bench", folder, "--planner", "bfs", "--out", out).exit_code == 0
    done = on_a_full_disk(disk, f"'{sys.executable}' -m qplan report '{out}' --html '{disk}/r.html' --plots "
                                f"'{disk}/p'; echo rc=$?; find '{disk}' -type f -size 0", env)
    assert "rc=2" in done.stdout and "r.html" not in done.stdout, done.stdout
    one_line(done.stderr, "No space left on device")
    return "a full --out and a full report disk: one line, exit 2, no 0-byte file"


# -- hostile inputs (issue 22) ---------------------------------------------------------------------

def hostile_run_folder(work: Path) -> str:
    folder = problem_folder(work, count=2)
    out = work / "run"
    assert cli("bench", folder, "--planner", "bfs", "--out", out).exit_code == 0
    secret = work / "elsewhere"
    secret.write_text("TOPSECRET-4242")
    path = out / "results.jsonl"
    data = [json.loads(line) for line in path.read_text().splitlines()]
    data[0]["trace_file"] = "../elsewhere"
    data[1]["trace_file"] = str(secret)
    path.write_text("".join(json.dumps(r) + "\n" for r in data))
    done = cli("report", out, "--graphs", work / "g", "--html", work / "r.html")
    assert done.exit_code == 0, done.stderr
    leaked = [p for p in [*(work / "g").rglob("*"), work / "r.html"] if p.is_file() and b"TOPSECRET" in p.read_bytes()]
    assert not leaked, leaked
    return "trace paths outside the run folder are not read"


def hostile_problems(work: Path) -> str:
    domain = DOMAINS / "blocksworld" / "domain.pddl"
    checked = []
    deep = work / "deep.pddl"
    deep.write_text("(define (problem p) (:domain blocksworld) (:objects a b) (:init (handempty) (ontable a)"
                    " (ontable b) (clear a) (clear b)) (:goal " + "(and " * 500 + "(on a b)" + ")" * 501 + ")")
    named = work / "named.pddl"
    named.write_text('(define (problem p) (:domain blocksworld) (:objects a"<x> b) (:init (handempty)'
                     ' (ontable b) (clear b)) (:goal (on b b)))')
    for path, word in ((deep, "nested more than"), (named, "not a PDDL name")):
        done = cli("bench", path, "--domain", domain, "--planner", "bfs", "--out", work / "run")
        assert done.exit_code == 2, done.stderr
        one_line(done.stderr, str(path), word)
        checked.append(word)
    names = [f"b{i}" for i in range(700)]
    big = work / "big.pddl"
    big.write_text(f"(define (problem big) (:domain blocksworld) (:objects {' '.join(names)}) (:init (handempty) "
                   + " ".join(f"(ontable {n}) (clear {n})" for n in names) + ") (:goal (on b0 b1)))")
    started = time.monotonic()
    done = cli("solve", big, "--domain", domain, "--planner", "bfs", "--budget", "5", "--deadline", "1")
    assert done.exit_code == 2, done.stderr
    one_line(done.stderr, "stopped at the --deadline")
    checked.append(f"grounding 700 blocks stopped by --deadline 1 after {time.monotonic() - started:.1f} s")
    return "; ".join(checked)


CASES = [
    Case("lock-refuses-a-second-bench", "One bench per folder; --dry-run does not take the lock",
         lock_refuses_a_second_bench, smoke=False),
    Case("kill-9-then-resume", "A crash can lose only the runs in flight; a stale lock never blocks a resume",
         kill_9_then_resume, smoke=False),
    Case("sigterm-and-sigint", "Ctrl-C or SIGTERM stops cleanly: 130/143, run.json ended, kept = rows",
         sigterm_and_sigint, smoke=False),
    Case("duplicates-collapse", "One result per run however its problem is named", duplicates_collapse,
         smoke=False),
    Case("cut-lines", "A half-written line is skipped and cut off; a whole one without newline is kept", cut_lines,
         smoke=False),
    Case("settings-from-rows", "Settings are judged from the results, run.json deleted", settings_from_rows),
    Case("server-errors-retried", "Infrastructure errors exit 1 and are run again on resume",
         server_errors_are_retried_on_resume, smoke=False),
    Case("401-stops", "A 401 stops the bench from starting more runs and exits 2", a_401_stops_the_bench,
         smoke=False),
    Case("no-key-stored", "No key is stored (provider keys, echoed keys, URL credentials)", no_key_in_any_file,
         smoke=False),
    Case("usage-errors", "User-side problems are usage errors (one line, exit 2)", usage_errors),
    Case("full-disks", "A full --out or report disk is a usage error; outputs whole or absent", full_disks,
         smoke=False),
    Case("hostile-run-folder", "A results row cannot make report read a file outside RUN_DIR", hostile_run_folder),
    Case("hostile-problems", "Names outside PDDL, deep nesting and huge groundings end in one line",
         hostile_problems),
]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-k", dest="pattern", default="", help="only cases whose name holds this")
    args = options(__doc__, parser)
    chosen = [c for c in CASES if (c.smoke or not args.smoke) and args.pattern in c.name]
    results = {"pass": 0, "fail": 0, "skip": 0}
    started = time.monotonic()
    for case in chosen:
        work = Path(tempfile.mkdtemp(prefix=f"qplan-fault-{case.name}-"))
        (work / "home").mkdir()
        saved = dict(os.environ)
        os.environ["QPLAN_HOME"] = str(work / "home")
        os.environ["COLUMNS"] = "200"
        begun = time.monotonic()
        try:
            detail = case.check(work)
            outcome = "pass"
        except Skip as exc:
            outcome, detail = "skip", str(exc)
        except (AssertionError, sqlite3.Error, OSError, json.JSONDecodeError, ValueError) as exc:
            outcome, detail = "fail", f"{type(exc).__name__}: {exc}".replace("\n", " ")[:400]
        finally:
            os.environ.clear()
            os.environ.update(saved)
        results[outcome] += 1
        print(f"{outcome.upper():4} {case.name} ({time.monotonic() - begun:.1f} s): {case.guarantee}. {detail}",
              flush=True)
        if outcome != "fail":
            shutil.rmtree(work, ignore_errors=True)
        else:
            print(f"     kept {work} for a look", flush=True)
    print(f"{len(chosen)} cases: {results['pass']} passed, {results['fail']} failed, {results['skip']} skipped "
          f"in {time.monotonic() - started:.0f} s")
    record("fault cases kept their guarantee", results["pass"], "cases", "cases run",
           ratio=results["pass"] / max(1, len(chosen) - results["skip"]), note=f"{results['fail']} failed")
    return 1 if results["fail"] else 0


if __name__ == "__main__":
    sys.exit(main())
