"""What every benchmark script shares: paths, the ``--smoke`` switch, recording a figure, and
the one way the scripts drive a bench.

A script records each figure it measures with ``record(name, value, unit, ...)``. The line is
printed, and when QPLAN_BENCH_FIGURES names a file (``run_all.py`` and the smoke test set it)
the figure is appended to it as one JSON object, so ``make bench`` gathers one table from all
scripts and the smoke test can check every script still produces its figures.

Adding a figure to ``make bench`` is one small script in this folder::

    from common import options, record
    args = options(__doc__)
    ... measure ...
    record("thing.rate", rate, "/s", compared_with="the other thing", baseline=other_rate)

and one line in ``run_all.py``'s list.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared"
FIGURES_ENV = "QPLAN_BENCH_FIGURES"
# Units whose larger value is the better one (rates, counts of successes); smaller is better otherwise.
HIGHER_IS_BETTER = {"/s", "share", "runs", "domains", "cases"}

SMOKE = False  # set by options(): the script runs at its smoke size


def options(doc: str | None, parser: argparse.ArgumentParser | None = None) -> argparse.Namespace:
    """Parse the script's arguments, with ``--smoke`` added to whatever ``parser`` declares."""
    global SMOKE
    parser = parser or argparse.ArgumentParser(description=(doc or "").split("\n\n")[0])
    parser.add_argument("--smoke", action="store_true", help="a size that runs in seconds (the test suite's)")
    args = parser.parse_args()
    SMOKE = args.smoke
    return args


def size(full, smoke):
    """``smoke`` under ``--smoke``, ``full`` otherwise."""
    return smoke if SMOKE else full


def record(name: str, value: float, unit: str, compared_with: str | None = None, baseline: float | None = None,
           ratio: float | None = None, note: str = "") -> dict:
    """Print one figure and add it to the run's figures file.

    ``baseline`` is the compared quantity measured in the same run, in the same unit; the
    ratio is then value / baseline. Give ``ratio`` directly when the comparison is not a
    quantity of the same unit (a goal, a figure from a paper).
    """
    if baseline is not None and ratio is None:
        ratio = value / baseline if baseline else None
    if not math.isfinite(value):
        raise ValueError(f"figure {name}: {value} is not a number")
    figure = {"name": name, "value": value, "unit": unit, "compared_with": compared_with,
              "baseline": baseline, "ratio": ratio, "note": note,
              "better": "higher" if unit in HIGHER_IS_BETTER else "lower",
              "script": Path(sys.argv[0]).name, "smoke": SMOKE}
    versus = ""
    if compared_with:
        versus = f"  vs {compared_with}" + (f" {_number(baseline)} {unit}" if baseline is not None else "")
        versus += f": {_number(ratio)}x" if ratio is not None else ""
    print(f"figure {name} = {_number(value)} {unit}{versus}{f'  ({note})' if note else ''}", flush=True)
    target = os.environ.get(FIGURES_ENV)
    if target:
        with open(target, "a") as handle:
            handle.write(json.dumps(figure) + "\n")
    return figure


def skip(reason: str) -> None:
    """End the script because its input is absent (the driver lists it as skipped, with the reason)."""
    target = os.environ.get(FIGURES_ENV)
    if target:
        with open(target, "a") as handle:
            handle.write(json.dumps({"skipped": reason, "script": Path(sys.argv[0]).name}) + "\n")
    print(f"skipped: {reason}")
    sys.exit(0)


def _number(value) -> str:
    if value is None:
        return "-"
    if isinstance(value, int) or (abs(value) >= 100 and value == value and math.isfinite(value)):
        return f"{value:,.0f}"
    if abs(value) >= 10:
        return f"{value:.1f}"
    return f"{value:.3g}"


def fresh_home() -> Path:
    """Point QPLAN_HOME at a throwaway folder: no cache, log or key of the user's is read or written."""
    home = Path(tempfile.mkdtemp(prefix="qplan-bench-home-"))
    os.environ["QPLAN_HOME"] = str(home)
    return home


def planbench_blocksworld() -> list[Path]:
    """PlanBench's 600 Blocksworld problems as the paper uses them (instance-1 of each set left out)."""
    base = SHARED / "planbench" / "blocksworld"
    if not base.is_dir():
        skip(f"{base} is absent (the PlanBench files live in ../shared beside the checkout)")
    problems = []
    for folder, last in (("generated_basic", 501), ("generated_basic_3", 101)):
        problems += [base / folder / f"instance-{i}.pddl" for i in range(2, last + 1)]
    return problems


# -- driving a bench -----------------------------------------------------------------------
# Every script that runs `qplan bench` in-process goes through run_bench, so a change of the
# bench driver's interface is met here once.

def run_bench(problems: list, planners: list[str], out: Path, **config):
    """Run one bench to completion; returns (wall seconds, the driver's outcome).

    ``config`` are the bench's settings (model, jobs, executor, ray_address, cache, ...).
    """
    from qplan.bench.driver import Bench
    from qplan.bench.plan import BenchConfig

    settings = BenchConfig(problems=[str(p) for p in problems], planners=planners, out=Path(out), **config)
    started = time.perf_counter()
    outcome = Bench(settings).run()
    return time.perf_counter() - started, outcome


def runs_done(outcome) -> int:
    return outcome.tally.done


def infra_errors(outcome) -> int:
    """How many runs ended in an infrastructure error (a worker lost, a crash outside the planner)."""
    return outcome.infra_errors + outcome.infrastructure_errors


def run_timings(outcome) -> list[dict]:
    """Per-run time stamps (submitted, started, ended, received, host, pid) the Ray executor brings back."""
    return list(outcome.timings)


SCRIPTED = "bench"  # fake/bench: the scripted model of the overhead benchmarks


def scripted_reply(messages) -> str:
    return "Action Sequence: pick-up(a), stack(a,b)"


def scripted_workers() -> None:
    """Ray's worker_process_setup_hook: the scripted model answers in every worker too."""
    from qplan.llm.fake import scripted

    scripted(SCRIPTED).default = scripted_reply


SCRIPTED_RUNTIME_ENV = {"worker_process_setup_hook": "benchmarks.common.scripted_workers"}


def ray_address_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--ray-address", default=None, metavar="HOST:PORT",
                        help="a running Ray head to use (its token in RAY_AUTH_TOKEN) instead of starting one: "
                             "the smoke test's, shared by its Ray scripts")


def ray_cluster(cpus: int = 2, address: str | None = None):
    """A throwaway Ray head on 127.0.0.1 (free ports, own temp folder), as a context manager
    yielding its address; the driver joins it with the token it sets in RAY_AUTH_TOKEN.
    Given an ``address`` (``--ray-address``), that running head is used and left running."""
    from contextlib import contextmanager, nullcontext

    if address:
        if not os.environ.get("RAY_AUTH_TOKEN"):
            sys.exit("--ray-address needs the cluster's token in RAY_AUTH_TOKEN")
        return nullcontext(address)
    sys.path.insert(0, str(ROOT))  # the head helper is shared with the Ray tests
    from tests.ray_head import HeadFailed, head_node

    @contextmanager
    def cluster():
        try:
            with head_node(cpus=cpus, object_store_mb=200, env={"PYTHONPATH": str(ROOT)}, ray_defaults=True) as head:
                os.environ["RAY_AUTH_TOKEN"] = head.token
                yield head.address
        except HeadFailed as exc:
            sys.exit(str(exc))

    return cluster()
