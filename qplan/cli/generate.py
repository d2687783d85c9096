"""qplan generate: seeded problem sets with optimal lengths."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from qplan.cli import options as opt
from qplan.cli.errors import clean_exit


@clean_exit
def generate(
    domain: Annotated[str, typer.Argument(help="blocksworld, gripper, grippers, logistics or cooking.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder to write problems, domain.pddl and meta.json into.")],
    count: Annotated[int | None, typer.Option("--count", "-n", min=1,
                                              help="How many problems (default 100; cooking: 10, one per family).")] = None,
    seed: opt.Seed = 0,
    min_length: Annotated[int, typer.Option("--min-length", min=0, help="Shortest optimal plan accepted.")] = 4,
    max_length: Annotated[int, typer.Option("--max-length", min=1, help="Longest optimal plan accepted.")] = 20,
    force: Annotated[bool, typer.Option("--force", help="Replace the problems and meta.json already in --out.")] = False,
) -> None:
    """Write COUNT seeded problems with their optimal lengths in meta.json.

    PDDL domains: optimal plans from Fast Downward A*+LM-cut. Cooking: problem i is task family
    i % 10 with seed SEED + i // 10, distractor stations and items added and objects renamed;
    optimal plans from A* search over the simulator (admissible heuristic, so optimal).

    A folder that already holds problems is refused (stale ones would outlive the new
    meta.json) unless --force, which removes them first.
    """
    from rich.console import Console

    from qplan.domains.problemset import generate_set, generator

    console = Console(stderr=True)
    from qplan.domains.problemset import clear_problem_folder

    clear_problem_folder(out, force)

    def progress(done: int, total: int) -> None:
        if console.is_terminal:
            console.print(f"\r{done}/{total}", end="")

    if domain == "cooking":
        from qplan.domains.cooking.tasks import generate_cooking

        meta = generate_cooking(count or 10, seed, out, progress)
    else:
        generator(domain)
        meta = generate_set(domain, count or 100, seed, out, min_length, max_length, progress)
    if console.is_terminal:
        console.print()
    lengths = [p["optimal_length"] for p in meta["problems"].values()]
    print(f"wrote {len(lengths)} {domain} problems to {out} "
          f"(optimal length {min(lengths)}-{max(lengths)}, mean {sum(lengths) / len(lengths):.1f})")
