"""qplan planners: the registry as a table, with every planner's options and defaults."""

from __future__ import annotations

import json
import sys
from typing import Annotated

import typer

from qplan.cli import options as opt
from qplan.cli.errors import clean_exit


def _default(field) -> object:
    return None if field.is_required() else field.get_default(call_default_factory=True)


def _type(field) -> str:
    text = str(field.annotation).replace("typing.", "").replace("<class '", "").replace("'>", "")
    return text.replace("Literal", "one of ").replace("NoneType", "None")


@clean_exit
def planners(
    json_out: opt.Json = False,
    details: Annotated[bool, typer.Option("--details", help="Every option with its type, default and meaning.")] = False,
) -> None:
    """List every planner name, whether it needs a model, its options with their defaults, and what it does."""
    from qplan.planners.registry import all_specs, plugin_problems

    for problem in plugin_problems():  # a broken plugin is one line; the others are listed
        print(f"qplan: {problem.line()}", file=sys.stderr)
    rows = []
    for s in all_specs().values():
        cls = s.planner_class()
        fields = s.option_fields()
        rows.append({"name": s.name, "package": s.package, "family": s.family, "needs_model": cls.needs_model,
                     "problem_kinds": sorted(cls.problem_kinds), "description": s.description,
                     "preset": dict(s.preset),
                     "options": {k: {"default": _default(f), "type": _type(f), "help": f.description or ""}
                                 for k, f in fields.items()},
                     "profiles": {"paper": dict(cls.paper_profile)} if cls.paper_profile is not None else {}})
    if json_out:
        print(json.dumps(rows))
        return
    from rich.console import Console
    from rich.table import Table

    console = Console()
    if details:
        console.print("-o profile=paper runs boomerang, toi-bfs, toi-dfs and react as the paper's published code "
                      "did: it sets the options marked 'paper:' below, each of which can also be set alone "
                      "(docs/faithfulness.md measures their effect on the recorded runs).\n", highlight=False)
        for row in rows:
            console.print(f"[bold]{row['name']}[/bold] ({row['family']}): {row['description']}", highlight=False)
            paper = row["profiles"].get("paper", {})
            for key, info in row["options"].items():
                mark = f" [paper: {paper[key]}]" if key in paper else ""
                console.print(f"  -o {key}={info['default']}{mark}  ({info['type']}) {info['help']}",
                              highlight=False, markup=False)
        return
    # Options wrap at their commas rather than being cut ("carry_feedback=Fals…"): a reader
    # copies them into -o.
    table = Table("planner", "model", "options (defaults)", "description")
    longest = max((len(f"{k}={v['default']}") for row in rows for k, v in row["options"].items()), default=1)
    table.columns[2].min_width = min(longest, 28)
    table.columns[2].overflow = "fold"
    table.columns[0].overflow = "fold"
    for row in rows:
        note = "" if "cooking" in row["problem_kinds"] else " (PDDL problems only)"
        if row["package"] != "qplan":
            note += f" [from {row['package']}]"
        own = "\n".join(f"{k}={v['default']}" for k, v in row["options"].items())
        table.add_row(row["name"], "yes" if row["needs_model"] else "no", own or "-", row["description"] + note)
    console.print(table)
