"""How many IPC domains of the Fast Downward benchmark collection qplan loads as a world model.

Runs over a local copy of the public aibasel/downward-benchmarks repository (not shipped:
point DOWNWARD_BENCHMARKS at it, or pass its path). For every domain of the collection's
STRIPS suites (optimal_strips + satisficing_strips) and ADL suites (optimal_adl +
satisficing_adl), the smallest problem is loaded with ``--world auto`` and, for comparison,
with pddlgym alone; a load counts when the world lists the valid actions of the initial
state. Refusals are printed with their one-line reason. ``--smoke`` runs the same code over a
small collection laid out from the shipped domains (one suite, each domain's first problem).

    python benchmarks/ipc_load.py [PATH_TO_DOWNWARD_BENCHMARKS] [--smoke]
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import shutil
import tempfile
import time
from collections import Counter
from pathlib import Path

from common import ROOT, options, record, skip

from qplan.core.errors import QplanError
from qplan.domains.load import load_problem
from qplan.domains.sas import translate

translate.TIMEOUT_S = 60.0

CANDIDATES = [os.environ.get("DOWNWARD_BENCHMARKS", ""), str(ROOT.parent / "downward-benchmarks"),
              "/tmp/downward-benchmarks", "/tmp/dwb"]


def collection(given: str | None) -> Path:
    for raw in ([given] if given else []) + CANDIDATES:
        if raw and (Path(raw) / "suites.py").is_file():
            return Path(raw)
    skip("no copy of aibasel/downward-benchmarks found (set DOWNWARD_BENCHMARKS)")


def shipped_collection() -> Path:
    """The shipped PDDL domains laid out as the collection is: domain/domain.pddl + problems, suites.py."""
    root = Path(tempfile.mkdtemp(prefix="qplan-ipc-smoke-"))
    names = []
    for folder in sorted((ROOT / "domains").iterdir()):
        if (folder / "domain.pddl").is_file():
            (root / folder.name).mkdir()
            shutil.copyfile(folder / "domain.pddl", root / folder.name / "domain.pddl")
            shutil.copyfile(folder / "problems" / "p001.pddl", root / folder.name / "p001.pddl")
            names.append(folder.name)
    (root / "suites.py").write_text(f"def suite_optimal_strips():\n    return {names!r}\n\n\n"
                                    "def suite_satisficing_strips():\n    return []\n\n\n"
                                    "def suite_optimal_adl():\n    return []\n\n\n"
                                    "def suite_satisficing_adl():\n    return []\n")
    return root


def suites(root: Path) -> dict[str, list[str]]:
    spec = importlib.util.spec_from_file_location("suites", root / "suites.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    strips = sorted(set(module.suite_optimal_strips() + module.suite_satisficing_strips()))
    adl = sorted(set(module.suite_optimal_adl() + module.suite_satisficing_adl()))
    return {"strips": strips, "adl": adl}


def smallest_problem(folder: Path) -> tuple[Path, Path] | None:
    """The domain's smallest problem file and its domain file, by the collection's naming rules."""
    problems = sorted((p for p in folder.glob("*.pddl") if "domain" not in p.name),
                      key=lambda p: (p.stat().st_size, p.name))
    for problem in problems:
        for name in ("domain.pddl", f"domain_{problem.name}", f"{problem.name[:3]}-domain.pddl",
                     f"domain-{problem.name}"):
            if (folder / name).is_file():
                return folder / name, problem
    return None


def try_load(domain: Path, problem: Path, world: str) -> str | None:
    try:
        loaded = load_problem(problem, domain, world)
        loaded.world.valid_actions(loaded.world.initial_state())
    except QplanError as exc:
        return str(exc) or type(exc).__name__
    return None


def main() -> None:
    parser = argparse.ArgumentParser(description="IPC domains that load as a world model")
    parser.add_argument("collection", nargs="?", help="a copy of aibasel/downward-benchmarks")
    args = options(__doc__, parser)
    root = shipped_collection() if args.smoke else collection(args.collection)
    for suite, names in suites(root).items():
        if not names:
            continue
        counts: Counter[str] = Counter()
        backends: Counter[str] = Counter()
        started = time.perf_counter()
        for name in names:
            found = smallest_problem(root / name)
            if found is None:
                print(f"  {suite} {name}: no problem with a domain file in the copy")
                counts["missing"] += 1
                continue
            domain, problem = found
            error = try_load(domain, problem, "auto")
            gym_error = try_load(domain, problem, "pddlgym")
            counts["auto"] += error is None
            counts["pddlgym"] += gym_error is None
            if error is None:
                backends["pddlgym" if gym_error is None else "sas"] += 1
            else:
                print(f"  {suite} {name}: refused: {error}")
        total = len(names) - counts["missing"]
        print(f"{suite}: {counts['auto']}/{total} domains load with --world auto "
              f"({backends['pddlgym']} through pddlgym, {backends['sas']} through the translator); "
              f"pddlgym alone loads {counts['pddlgym']}/{total}  [{time.perf_counter() - started:.0f} s]")
        record(f"ipc_load.{suite}.domains_loaded", counts["auto"], "domains", compared_with="pddlgym alone",
               baseline=counts["pddlgym"], note=f"of {total}, --world auto, smallest problem per domain")


if __name__ == "__main__":
    main()
