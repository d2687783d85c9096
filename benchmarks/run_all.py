"""Run the benchmark scripts and gather their figures into one table (what `make bench` runs).

Each script runs as a child process; the figures it records (benchmarks/common.py ``record``)
are collected into ``OUT/benchmarks.json`` and ``OUT/benchmarks.md`` with the machine (cores,
load before and after), the versions of qplan and its peers, and the git commit. Each script's
output goes to ``OUT/logs/<script>.log``. The exit code is 1 when any script failed.

    python benchmarks/run_all.py [--smoke | --all] [--out bench-out] [--only SCRIPT ...]

Default: every benchmark at its normal size except the long ones, which run with a smaller
limit; ``--all`` runs those at full size too (the 600-problem Ray comparison, the nine Fast
Downward configurations on 600 problems, the IPC collection, the 100 cooking variants, make
demo's commands); ``--smoke`` runs every script at its smoke size (a few minutes in all).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

# (script, arguments at --smoke, in `make bench`, in `make bench-all`); None: not run at that tier.
SCRIPTS: list[tuple[str, list[str] | None, list[str] | None, list[str] | None]] = [
    ("help_time.py", [], [], []),
    ("oracle_overhead.py", [], [], []),
    ("world_peers.py", [], [], []),
    ("sas_world.py", [], [], []),
    ("classical_overhead.py", [], [], []),
    ("llm_client.py", [], [], []),
    ("bench_overhead.py", ["--executor", "ray"], ["--executor", "ray"], ["--executor", "ray"]),
    ("report_scale.py", [], [], []),
    ("paper_boomerang_replay.py", [], [], []),
    ("paper_replay.py", [], ["--quick"], []),
    ("cooking_sim.py", [], [], ["--all"]),
    ("classical_planbench.py", [], ["--limit", "60"], []),
    ("ray_executor.py", [], ["--limit", "100"], []),
    ("readme_local_example.py", [], [], ["--demo"]),
    ("ipc_load.py", [], None, []),
    ("served_world.py", [], [], []),
    ("fault_injection.py", [], [], []),
    ("ray_faults.py", [], None, []),
    ("planbench_compare.py", [], ["--no-autotos"], []),
    ("autotos_sandbox.py", [], [], []),
]
PACKAGES = ["pddlgym", "up-fast-downward", "fast-downward.translate", "pyperplan", "pymimir", "ray", "litellm",
            "pydantic", "llama-cpp-python"]


def machine(load_before: tuple[float, float, float]) -> dict:
    model = ""
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.is_file():
        model = next((line.split(":", 1)[1].strip() for line in cpuinfo.read_text().splitlines()
                      if line.startswith("model name")), "")
    return {"cores": os.cpu_count(), "cpu": model, "platform": platform.platform(),
            "load_before": [round(x, 2) for x in load_before],
            "load_after": [round(x, 2) for x in os.getloadavg()]}


def versions() -> dict:
    found = {"python": platform.python_version()}
    for name in ["qplan", *PACKAGES]:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = None
    return found


def git(*args: str) -> str:
    done = subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True)
    return done.stdout.strip() if done.returncode == 0 else ""


def run_script(script: str, args: list[str], smoke: bool, logs: Path) -> tuple[dict, list[dict]]:
    cmd = [sys.executable, str(HERE / script), *args, *(["--smoke"] if smoke else [])]
    with tempfile.TemporaryDirectory(prefix="qplan-bench-run-") as work:
        figures = Path(work) / "figures.jsonl"
        env = {**os.environ, "QPLAN_BENCH_FIGURES": str(figures), "QPLAN_HOME": str(Path(work) / "home"),
               "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))}
        started = time.perf_counter()
        with (logs / f"{Path(script).stem}.log").open("w") as log:
            done = subprocess.run(cmd, cwd=work, env=env, stdout=log, stderr=subprocess.STDOUT)
        seconds = time.perf_counter() - started
        rows = [json.loads(line) for line in figures.read_text().splitlines()] if figures.exists() else []
    skipped = [r["skipped"] for r in rows if "skipped" in r]
    figures_of = [r for r in rows if "skipped" not in r]
    status = "failed" if done.returncode else "skipped" if skipped else "ok" if figures_of else "no figures"
    entry = {"script": script, "args": args, "status": status, "seconds": round(seconds, 1),
             "exit_code": done.returncode, "reason": skipped[0] if skipped else ""}
    return entry, figures_of


def cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        if abs(value) >= 100:
            return f"{value:,.0f}"
        return f"{value:.3g}" if abs(value) < 10 else f"{value:.1f}"
    return str(value)


def markdown(report: dict) -> str:
    m, v = report["machine"], report["versions"]
    peers = ", ".join(f"{k} {v[k]}" for k in PACKAGES if v.get(k))
    lines = [
        f"# Benchmarks ({report['tier']})", "",
        f"Started {report['date']} at commit `{report['commit'][:10]}`{' (uncommitted changes)' if report['dirty'] else ''}"
        f" on {m['cores']} cores ({m['cpu'] or m['platform']}); load average {m['load_before'][0]:.2f} before, "
        f"{m['load_after'][0]:.2f} after; {report['seconds']:.0f} s in all.", "",
        f"Python {v['python']}, qplan {v.get('qplan')}; {peers}.", "",
        "| figure | value | unit | compared with | its value | ratio | note |",
        "|---|---|---|---|---|---|---|",
    ]
    for f in report["figures"]:
        ratio = f"{cell(f['ratio'])}×" if f["ratio"] is not None else ""
        lines.append(f"| `{f['name']}` | {cell(f['value'])} | {f['unit']} | {f['compared_with'] or ''} | "
                     f"{cell(f['baseline'])} | {ratio} | {f['note']} |")
    lines += ["", "| script | arguments | status | seconds |", "|---|---|---|---|"]
    for s in report["scripts"]:
        status = s["status"] + (f": {s['reason']}" if s["reason"] else "")
        lines.append(f"| `{s['script']}` | `{' '.join(s['args'])}` | {status} | {s['seconds']:.0f} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    tier = parser.add_mutually_exclusive_group()
    tier.add_argument("--smoke", action="store_true", help="every script at its smoke size")
    tier.add_argument("--all", action="store_true", help="the long benchmarks at full size too")
    parser.add_argument("--out", type=Path, default=ROOT / "bench-out")
    parser.add_argument("--only", nargs="+", default=None, help="only these scripts")
    args = parser.parse_args()
    known = [s for s, *_ in SCRIPTS]
    unknown = [s for s in args.only or [] if s not in known]
    if unknown:
        parser.error(f"unknown script {unknown[0]}; the scripts are {', '.join(known)}")
    listed = set(known) | {"common.py", "run_all.py", "compare.py"}
    missing = sorted(p.name for p in HERE.glob("*.py") if p.name not in listed)
    if missing:
        parser.error(f"{', '.join(missing)} not in run_all.py's SCRIPTS: add it there")
    logs = args.out / "logs"
    logs.mkdir(parents=True, exist_ok=True)
    load_before = os.getloadavg()
    # The commit and date of the code that runs: taken before, as files may change during a long run.
    date, commit = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC"), git("rev-parse", "HEAD")
    dirty = bool(git("status", "--porcelain", "--untracked-files=no"))
    started = time.perf_counter()
    scripts, figures = [], []
    for script, smoke_args, bench_args, all_args in SCRIPTS:
        chosen = smoke_args if args.smoke else all_args if args.all else bench_args
        if chosen is None or (args.only and script not in args.only):
            continue
        print(f"{script} {' '.join(chosen)}{' --smoke' if args.smoke else ''} ...", flush=True)
        entry, found = run_script(script, chosen, args.smoke, logs)
        print(f"  {entry['status']}{': ' + entry['reason'] if entry['reason'] else ''} in {entry['seconds']:.0f} s, "
              f"{len(found)} figures", flush=True)
        scripts.append(entry)
        figures += found
    report = {
        "date": date, "tier": "smoke" if args.smoke else "all" if args.all else "bench",
        "commit": commit, "dirty": dirty,
        "seconds": round(time.perf_counter() - started, 1),
        "machine": machine(load_before), "versions": versions(), "scripts": scripts, "figures": figures,
    }
    (args.out / "benchmarks.json").write_text(json.dumps(report, indent=1) + "\n")
    (args.out / "benchmarks.md").write_text(markdown(report))
    failed = [s["script"] for s in scripts if s["status"] in ("failed", "no figures")]
    print(f"{len(figures)} figures from {len(scripts)} scripts in {report['seconds']:.0f} s -> "
          f"{args.out / 'benchmarks.json'}, {args.out / 'benchmarks.md'}")
    if failed:
        print(f"failed: {', '.join(failed)} (logs in {logs})")
        sys.exit(1)


if __name__ == "__main__":
    main()
