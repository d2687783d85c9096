"""Ray benches under faults, as many times as asked: Ctrl-C at random moments of a bench of
fast runs, and the bench's own cluster stopped mid-bench. Each case must end with exit 130
(Ctrl-C) or one line naming the fault with a resume hint (a cluster that went away), its
``run.json`` ended, the "kept" count equal to the rows, and a resume that completes with
exactly one row per run. Only clusters started here are stopped.

    python benchmarks/ray_faults.py [--sigint 20] [--stops 3] [--seed 7] [--ray-address HOST:PORT] [--smoke]
"""

from __future__ import annotations

import argparse
import os
import random
import sys
import tempfile
import time
from contextlib import nullcontext
from pathlib import Path
from types import SimpleNamespace

from common import ROOT, options, ray_address_option, record, size

sys.path.insert(0, str(ROOT))
from tests.bench_helpers import problem_folder  # noqa: E402
from tests.ray_fault_helpers import ctrl_c_trial, env_for, head_stop_trial  # noqa: E402
from tests.ray_head import head_node  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sigint", type=int, default=20, help="Ctrl-C trials")
    parser.add_argument("--stops", type=int, default=3, help="cluster-stop trials")
    parser.add_argument("--seed", type=int, default=7)
    ray_address_option(parser)  # for the Ctrl-C trials; a cluster-stop trial starts (and stops) its own
    args = options(__doc__, parser)
    if args.smoke:  # one Ctrl-C; stopping clusters is the e2e test's (tests/e2e/test_ray_cluster_stop.py)
        args.sigint, args.stops = 1, 0
    rng = random.Random(args.seed)
    passed = failed = 0
    started = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="qplan-ray-faults-") as tmp:
        base = Path(tmp)
        count = size(4, 2)  # --smoke: two problems still leave runs in flight at the Ctrl-C
        total = 2 * count  # io and classical on each (ray_fault_helpers.bench_args)
        folder = problem_folder(base, count=count)
        control = base / "control"
        control.mkdir()
        cases = []
        with given_head(args.ray_address) or head_node(cpus=2, object_store_mb=100,
                                                       env={"PYTHONPATH": str(ROOT)}) as head:
            for n in range(args.sigint):
                cases.append((f"sigint {n + 1}", lambda n=n: ctrl_c_trial(
                    folder, base / f"sigint{n}", head.address, env_for(head, control), rng, total=total)))
            for name, case in cases:
                passed, failed = report(name, case, passed, failed)
        for n in range(args.stops):
            passed, failed = report(f"cluster stopped {n + 1}",
                                    lambda n=n: head_stop_trial(folder, base / f"stop{n}", control, head_node, total),
                                    passed, failed)
    print(f"ray faults: {time.perf_counter() - started:.0f} s")
    print(f"{passed} passed, {failed} failed")
    record("Ray fault trials kept their guarantee", passed, "cases", "trials run",
           ratio=passed / max(1, passed + failed), note=f"{args.sigint} Ctrl-C, {args.stops} cluster stops")
    return 1 if failed else 0


def given_head(address: str | None):
    """The running head ``--ray-address`` names, as ``head_node`` would yield it (left running)."""
    if not address:
        return None
    token = os.environ.get("RAY_AUTH_TOKEN")
    if not token:
        sys.exit("--ray-address needs the cluster's token in RAY_AUTH_TOKEN")
    return nullcontext(SimpleNamespace(address=address, token=token))


def report(name: str, case, passed: int, failed: int) -> tuple[int, int]:
    try:
        outcome = case()
    except AssertionError as exc:
        print(f"FAIL {name}: {' '.join(str(exc).split())[:400]}", flush=True)
        return passed, failed + 1
    print(f"ok   {name}: {outcome}", flush=True)
    return passed + 1, failed


if __name__ == "__main__":
    sys.exit(main())
