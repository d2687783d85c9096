"""qplan report: tables, plots and an HTML page from bench run folders."""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Annotated

import typer

from qplan.cli import options as opt
from qplan.cli.errors import clean_exit
from qplan.core.errors import UsageError

FORMATS = ("table", "markdown", "csv", "json")


def run_details(run_dirs: list[Path]) -> list[dict]:
    """The run.json of each run folder (how its runs were made), where there is one."""
    import json

    out = []
    for run_dir in run_dirs:
        folder = run_dir if run_dir.is_dir() else run_dir.parent
        manifest = folder / "run.json"
        if manifest.is_file():
            try:
                out.append({"folder": str(folder), **json.loads(manifest.read_text())})
            except ValueError:
                continue
    return out


@clean_exit
def report(
    run_dirs: Annotated[list[Path], typer.Argument(help="Run folders written by qplan bench (or results.jsonl files).")],
    fmt: Annotated[str, typer.Option("--format", "-f", help="table, markdown, csv or json.")] = "table",
    plots: Annotated[Path | None, typer.Option("--plots", help="Write PNG and SVG figures into this folder.")] = None,
    html_file: Annotated[Path | None, typer.Option("--html", help="Write one self-contained HTML report.")] = None,
    reference: Annotated[str | None, typer.Option("--reference", help="'paper': add the paper's numbers.")] = None,
    paper_runs: Annotated[Path | None, typer.Option("--paper-runs", help="The paper's recorded runs folder, for reference curves.")] = None,
    graphs: Annotated[Path | None, typer.Option("--graphs", help="Draw each run's explored graph into this folder, with a page per problem.")] = None,
    graph_limit: Annotated[int, typer.Option("--graph-limit", min=1, help="Most states drawn per graph.")] = 40,
) -> None:
    """Success within budget, WMQ, optimality, LLM calls, tokens and cost per domain x planner x model."""
    from qplan.bench.report.html import page as html_page
    from qplan.bench.report.metrics import table
    from qplan.bench.report.tables import csv_text, json_text, markdown, rich_table
    from qplan.bench.results import load_results

    opt.choice(fmt, FORMATS, "format")
    if reference is not None:
        opt.choice(reference, ("paper",), "reference")
    results = load_results(run_dirs)
    if not results:
        raise UsageError("no run results in " + ", ".join(map(str, run_dirs)))
    rows = table(results)
    with_reference = reference == "paper"
    if fmt == "table":
        from rich.console import Console

        console = Console()
        if not console.is_terminal:
            console = Console(width=240)  # a pipe or file gets the whole table, not a squeezed one
        console.print(rich_table(rows, with_reference, width=console.width))
    elif fmt == "markdown":
        print(markdown(rows, with_reference), end="")
    elif fmt == "csv":
        print(csv_text(rows, with_reference), end="")
    else:
        print(json_text(rows, with_reference), end="")

    section = ""
    if graphs is not None:
        from qplan.bench.report.graph_pages import draw_runs, report_section

        pages = draw_runs(run_dirs, graphs, graph_limit)
        if pages.dot_missing:
            typer.echo(f"qplan: Graphviz 'dot' is not installed (apt-get install graphviz): wrote only .dot "
                       f"layout sources to {graphs}", err=True)
        else:
            typer.echo(f"wrote {sum(r.image is not None for r in pages.runs)} graphs to {graphs} "
                       f"(one page per problem, listed in {pages.index})", err=True)
        if html_file is not None:
            section = report_section(pages, html_file)
    if plots is not None or html_file is not None:
        from qplan.bench.report.plots import write_plots
        from qplan.bench.report.reference import recorded_curves

        recorded = recorded_curves(paper_runs) if (with_reference and paper_runs) else None
        folder = plots if plots is not None else Path(tempfile.mkdtemp(prefix="qplan-plots-"))
        images = write_plots(results, folder, reference=with_reference, recorded=recorded)
        if plots is not None:
            typer.echo(f"wrote {len(images)} figures to {plots}", err=True)
        if html_file is not None:
            html_file.parent.mkdir(parents=True, exist_ok=True)
            html_file.write_text(html_page(rows, images, with_reference, extra=section, details=run_details(run_dirs)))
            typer.echo(f"wrote {html_file}", err=True)
