"""The qplan command: wiring only."""

from __future__ import annotations

import typer

from qplan.cli import llm
from qplan.cli.bench import bench
from qplan.cli.errors import OneLineErrors
from qplan.cli.generate import generate
from qplan.cli.optimal import optimal
from qplan.cli.planners import planners
from qplan.cli.replay import replay
from qplan.cli.report import report
from qplan.cli.serve_world import serve_world
from qplan.cli.solve import solve
from qplan.cli.validate import validate
from qplan.cli.worlds import worlds

app = typer.Typer(
    name="qplan",
    help="Query-efficient planning with language models: solve, benchmark and compare planners by world-model queries.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_show_locals=False,
    rich_markup_mode=None,
    cls=OneLineErrors,
)


def _version(value: bool) -> None:
    if value:
        import qplan

        print(f"qplan {qplan.__version__}")
        raise typer.Exit(0)


@app.callback()
def _root(version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                       help="Print qplan's version and exit.")) -> None:
    """Query-efficient planning with language models: solve, benchmark and compare planners by world-model queries."""


app.command("solve")(solve)
app.command("validate")(validate)
app.command("generate")(generate)
app.command("planners")(planners)
app.command("bench")(bench)
app.command("replay")(replay)
app.command("report")(report)
app.command("worlds")(worlds)
app.command("serve-world")(serve_world)
app.command("optimal")(optimal)
app.add_typer(llm.app, name="llm")


def main() -> None:
    try:
        app()
    except KeyboardInterrupt:  # Ctrl-C before a command's own handling started (while typer builds)
        import sys

        print("qplan: interrupted", file=sys.stderr)
        raise SystemExit(130) from None
