"""qplan planners: the registry as a table."""

from __future__ import annotations

import json
from typing import Annotated

import typer

from qplan.cli import options as opt
from qplan.cli.errors import clean_exit


@clean_exit
def planners(
    json_out: opt.Json = False,
    details: Annotated[bool, typer.Option("--details", help="Also list the options of each planner's paper profile.")] = False,
) -> None:
    """List every planner name, whether it needs a model, and what it does."""
    from qplan.planners.profiles import OPTIONS
    from qplan.planners.registry import PLANNERS

    if json_out:
        rows = []
        for s in PLANNERS.values():
            row = {"name": s.name, "family": s.family, "needs_model": s.needs_model, "pddl_only": s.pddl_only,
                   "description": s.description}
            if details:
                row["profiles"] = {"paper": [vars(o) for o in OPTIONS.get(s.name, [])]} if s.name in OPTIONS else {}
            rows.append(row)
        print(json.dumps(rows))
        return
    from rich.console import Console
    from rich.table import Table

    table = Table("planner", "model", "description")
    for s in PLANNERS.values():
        note = " (PDDL problems only)" if s.pddl_only else ""
        table.add_row(s.name, "yes" if s.needs_model else "no", s.description + note)
    console = Console()
    console.print(table)
    if not details:
        return
    console.print("\n-o profile=paper runs these planners as the paper's published code did; each option below "
                  "can also be set alone (docs/faithfulness.md measures their effect on the recorded runs).",
                  highlight=False)
    for name, options in OPTIONS.items():
        table = Table("option", "default", "paper", "meaning", title=name, title_justify="left")
        for o in options:
            table.add_row(o.name, o.default, o.paper, o.help)
        console.print(table)
