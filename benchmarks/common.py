"""Helpers shared by the benchmark scripts."""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared"


def planbench_blocksworld() -> list[Path]:
    """PlanBench's 600 Blocksworld problems as the paper uses them (instance-1 of each set left out)."""
    base = SHARED / "planbench" / "blocksworld"
    if not base.is_dir():
        sys.exit(f"skipped: {base} is absent (the PlanBench files live in ../shared beside the checkout)")
    problems = []
    for folder, last in (("generated_basic", 501), ("generated_basic_3", 101)):
        problems += [base / folder / f"instance-{i}.pddl" for i in range(2, last + 1)]
    return problems
