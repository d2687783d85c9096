"""qplan generate: seeded problem sets with optimal lengths."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from qplan.cli import options as opt
from qplan.cli.errors import clean_exit


@clean_exit
def generate(
    domain: Annotated[str, typer.Argument(help="blocksworld, gripper, grippers or logistics.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder to write problems, domain.pddl and meta.json into.")],
    count: Annotated[int, typer.Option("--count", "-n", min=1, help="How many problems.")] = 100,
    seed: opt.Seed = 0,
    min_length: Annotated[int, typer.Option("--min-length", min=0, help="Shortest optimal plan accepted.")] = 4,
    max_length: Annotated[int, typer.Option("--max-length", min=1, help="Longest optimal plan accepted.")] = 20,
) -> None:
    """Write COUNT problems; each problem's optimal plan (Fast Downward A*+LM-cut) goes in meta.json."""
    from rich.console import Console

    from qplan.domains.problemset import generate_set, generator

    generator(domain)
    console = Console(stderr=True)

    def progress(done: int, total: int) -> None:
        if console.is_terminal:
            console.print(f"\r{done}/{total}", end="")

    meta = generate_set(domain, count, seed, out, min_length, max_length, progress)
    if console.is_terminal:
        console.print()
    lengths = [p["optimal_length"] for p in meta["problems"].values()]
    print(f"wrote {len(lengths)} {domain} problems to {out} "
          f"(optimal length {min(lengths)}-{max(lengths)}, mean {sum(lengths) / len(lengths):.1f})")
