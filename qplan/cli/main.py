"""The qplan command: wiring only."""

from __future__ import annotations

import typer

from qplan.cli import llm
from qplan.cli.bench import bench
from qplan.cli.generate import generate
from qplan.cli.planners import planners
from qplan.cli.replay import replay
from qplan.cli.report import report
from qplan.cli.solve import solve
from qplan.cli.validate import validate

app = typer.Typer(
    name="qplan",
    help="Query-efficient planning with language models: solve, benchmark and compare planners by world-model queries.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_show_locals=False,
    rich_markup_mode=None,
)
app.command("solve")(solve)
app.command("validate")(validate)
app.command("generate")(generate)
app.command("planners")(planners)
app.command("bench")(bench)
app.command("replay")(replay)
app.command("report")(report)
app.add_typer(llm.app, name="llm")


def main() -> None:
    app()
