"""qplan worlds: the world models qplan can load, built in and from plugins."""

from __future__ import annotations

import json
import sys

from qplan.cli import options as opt
from qplan.cli.errors import clean_exit

BUILT_IN = [
    ("pddl", "qplan", ".pddl", "PDDL problems (pddlgym, or Fast Downward's grounding with --world sas)"),
    ("cooking", "qplan", ".json", "the cooking simulator's tasks (JSON with \"kind\": \"cooking\")"),
    ("served", "qplan", "http://HOST:PORT", "a world model served by 'qplan serve-world'"),
]


@clean_exit
def worlds(json_out: opt.Json = False) -> None:
    """List the world models qplan can load: built in, and from installed plugins (qplan.worlds entry points)."""
    from qplan.domains.plugins import world_plugins

    plugins, broken = world_plugins()
    rows = [{"name": n, "package": p, "reads": r, "description": d} for n, p, r, d in BUILT_IN]
    rows += [{"name": w.name, "package": f"{w.package} {w.version}".strip(),
              "reads": ", ".join(w.suffixes) or "its own URIs", "description": w.description} for w in plugins]
    for problem in broken:
        print(f"qplan: {problem.line()}", file=sys.stderr)
    if json_out:
        print(json.dumps({"worlds": rows, "broken": [b.line() for b in broken]}))
        return
    from rich.console import Console
    from rich.table import Table

    table = Table("world", "package", "reads", "description")
    for row in rows:
        table.add_row(row["name"], row["package"], row["reads"], row["description"])
    Console().print(table)
