"""qplan planners: the registry as a table."""

from __future__ import annotations

import json

from qplan.cli import options as opt
from qplan.cli.errors import clean_exit


@clean_exit
def planners(json_out: opt.Json = False) -> None:
    """List every planner name, whether it needs a model, and what it does."""
    from qplan.planners.registry import PLANNERS

    if json_out:
        print(json.dumps([{"name": s.name, "family": s.family, "needs_model": s.needs_model,
                           "pddl_only": s.pddl_only, "description": s.description} for s in PLANNERS.values()]))
        return
    from rich.console import Console
    from rich.table import Table

    table = Table("planner", "model", "description")
    for s in PLANNERS.values():
        note = " (PDDL problems only)" if s.pddl_only else ""
        table.add_row(s.name, "yes" if s.needs_model else "no", s.description + note)
    Console().print(table)
