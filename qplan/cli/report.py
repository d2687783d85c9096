"""qplan report: tables, plots and an HTML page from bench run folders."""

from __future__ import annotations

import contextlib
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
                data = json.loads(manifest.read_text(errors="replace"))
            except ValueError:
                continue
            problem = _not_a_manifest(data)
            if problem:
                raise UsageError(f"{manifest} is not a bench manifest ({problem}); move it away to report "
                                 "without it")
            out.append({"folder": str(folder), **data})
    return out


# The fields the report shows, with the shape each must have (a run.json may be edited by hand).
_MANIFEST_FIELDS = {"sessions": list, "versions": dict, "planners": list, "seeds": list, "planner_options": dict}


def _not_a_manifest(data: object) -> str | None:
    """What is wrong with a parsed run.json, or None when the report can show it."""
    if not isinstance(data, dict):
        return f"it holds a JSON {type(data).__name__}, not an object"
    for name, kind in _MANIFEST_FIELDS.items():
        if data.get(name) is not None and not isinstance(data[name], kind):
            return f"its {name} is not a {'list' if kind is list else 'mapping'}"
    for session in data.get("sessions") or []:
        if not isinstance(session, dict):
            return "a session is not a mapping"
        command = session.get("command")
        if command is not None and not (isinstance(command, list) and all(isinstance(w, str) for w in command)):
            return "a session's command is not a list of words"
    return None


def _flag_strangers(run_dirs: list[Path]) -> None:
    """Warn (one line per folder) about rows that look copied in from another bench."""
    import json

    from qplan.bench.report.provenance import strangers
    from qplan.bench.results import iter_results

    for run_dir in run_dirs:
        folder = run_dir if run_dir.is_dir() else run_dir.parent
        results = folder / "results.jsonl" if run_dir.is_dir() else run_dir
        try:
            manifest = json.loads((folder / "run.json").read_text(errors="replace"))
        except (OSError, ValueError):
            manifest = None
        found = strangers(folder, list(iter_results(results)), manifest if isinstance(manifest, dict) else None)
        if found:
            row, why = found[0]
            more = f" and {len(found) - 1} more" if len(found) > 1 else ""
            typer.echo(f"qplan: warning: {results}: {len(found)} row{'s' if len(found) > 1 else ''} not from this "
                       f"bench ({row.problem}: {why}{more}); counted anyway, remove {'them' if len(found) > 1 else 'it'}"
                       " if pasted in", err=True)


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
    from qplan.core.files import check_file, check_folder

    opt.choice(fmt, FORMATS, "format")
    if reference is not None:
        opt.choice(reference, ("paper",), "reference")
    # Outputs are checked before anything is read or drawn.
    if html_file is not None:
        check_file(html_file, "--html")
    for folder, name in ((plots, "--plots"), (graphs, "--graphs")):
        if folder is not None:
            check_folder(folder, name)
    results = load_results(run_dirs)
    details = run_details(run_dirs) if html_file is not None else []
    _flag_strangers(run_dirs)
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
        with contextlib.ExitStack() as stack:
            # The page alone inlines only the PNG files: no SVG drawn, and no folder left behind.
            folder = plots if plots is not None else Path(stack.enter_context(
                tempfile.TemporaryDirectory(prefix="qplan-plots-")))
            images = write_plots(results, folder, reference=with_reference, recorded=recorded,
                                 formats=("png", "svg") if plots is not None else ("png",))
            if plots is not None:
                typer.echo(f"wrote {len(images)} figures to {plots}", err=True)
            if html_file is not None:
                from qplan.core.files import write_atomic

                write_atomic(html_file, html_page(rows, images, with_reference, extra=section, details=details))
                typer.echo(f"wrote {html_file}", err=True)
