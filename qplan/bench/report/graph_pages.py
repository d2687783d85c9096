"""``qplan report --graphs DIR``: one explored-graph picture per run and one page per problem.

Each problem's page puts its planners side by side (inline SVG, so hovering a state shows its
facts); ``index.html`` lists the problems; the main HTML report links both.
"""

from __future__ import annotations

import hashlib
import html
import os
import re
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from qplan.bench.report.graph import DEFAULT_LIMIT, dot_available, draw_trace
from qplan.bench.tracefile import load_trace
from qplan.core.errors import QplanError
from qplan.core.files import write_atomic
from qplan.core.records import RunResult

STYLE = ("body{font-family:sans-serif;margin:2em;color:#222}.runs{display:flex;flex-wrap:wrap;gap:1em;"
         "align-items:flex-start}figure{margin:0;border:1px solid #ccc;padding:.5em;max-width:100%;overflow:auto}"
         "figcaption{font-size:13px;margin-bottom:.4em}td,th{border:1px solid #ccc;padding:3px 8px;"
         "vertical-align:top;font-size:13px}table{border-collapse:collapse}img.thumb{max-width:320px;max-height:200px}"
         ".run-graph svg{max-width:calc(50vw - 5em);height:auto}.run-graph{max-width:calc(50vw - 3em)}")


@dataclass
class RunGraph:
    result: RunResult
    image: Path | None  # the picture written (a .dot file when Graphviz is missing)
    note: str | None = None  # why there is no picture

    @property
    def label(self) -> str:
        r = self.result
        model = r.model.rsplit("/", 1)[-1] if r.model else None  # the full name is in the picture's caption
        return r.planner + (f" ({model})" if model else "") + (f" seed {r.seed}" if r.seed else "")

    @property
    def summary(self) -> str:
        r = self.result
        return f"{r.status}, WMQ {r.wmq}, plan of {r.plan_length} steps"


@dataclass
class GraphPages:
    folder: Path
    runs: list[RunGraph]
    dot_missing: bool
    names: dict[str, str] = field(default_factory=dict)  # problem label -> its page's file name

    def problems(self) -> dict[str, list[RunGraph]]:
        out: dict[str, list[RunGraph]] = {}
        for run in self.runs:
            out.setdefault(problem_label(run.result), []).append(run)
        return out

    def page(self, problem: str) -> Path:
        return self.folder / f"{self.names.get(problem) or slug(problem)}.html"

    @property
    def index(self) -> Path:
        return self.folder / "index.html"


def problem_label(result: RunResult) -> str:
    """A problem named so that shipped sets' ``problems/p001.pddl`` of two domains stay apart."""
    return f"{result.domain}/{result.problem}"


def slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9.-]+", "_", text.removesuffix(".pddl").removesuffix(".json")).strip("_") or "run"


def page_names(labels: Iterable[str]) -> dict[str, str]:
    """A file name per problem label, unique: labels whose slugs collide (``a b.pddl``,
    ``a_b.pddl`` and ``a&b.pddl`` are all ``a_b``) each get a digest of the label added."""
    by_slug: dict[str, list[str]] = {}
    for label in sorted(set(labels)):
        by_slug.setdefault(slug(label), []).append(label)
    names = {}
    for name, group in by_slug.items():
        for label in group:
            digest = hashlib.sha256(label.encode("utf-8", "surrogatepass")).hexdigest()[:8]
            names[label] = name if len(group) == 1 else f"{name}-{digest}"
    return names


def trace_of(run_dir: Path, result: RunResult) -> Path | None:
    """Where qplan bench wrote the trace of ``result`` in ``run_dir`` (each row names its file).

    A run folder may come from anyone: a row naming a file outside the folder (``../x``, an
    absolute path, a link leading out) gets no trace, so no other file is ever read.
    """
    if not result.trace_file or not inside(run_dir, result.trace_file):
        return None
    path = run_dir / result.trace_file
    return path if path.is_file() else None


def inside(run_dir: Path, relative: str) -> bool:
    """Whether ``relative`` names a file inside ``run_dir``, links followed."""
    if "\0" in relative or Path(relative).is_absolute():
        return False
    try:
        return (run_dir / relative).resolve().is_relative_to(run_dir.resolve())
    except (OSError, ValueError):
        return False


def draw_runs(run_dirs: Iterable[str | Path], folder: str | Path, max_states: int = DEFAULT_LIMIT) -> GraphPages:
    """Draw every run of ``run_dirs`` into ``folder`` and write the per-problem pages."""
    from qplan.bench.results import iter_results

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    found: list[tuple[Path, RunResult]] = []
    for run_dir in map(Path, run_dirs):
        results = run_dir / "results.jsonl" if run_dir.is_dir() else run_dir
        found.extend((results.parent, result) for result in iter_results(results))
    names = page_names(problem_label(result) for _, result in found)
    used: set[Path] = set()
    runs = [_draw(base, result, folder / names[problem_label(result)], max_states, used) for base, result in found]
    pages = GraphPages(folder, runs, dot_missing=not dot_available(), names=names)
    for problem, group in pages.problems().items():
        write_atomic(pages.page(problem), problem_page(problem, group, folder))
    write_atomic(pages.index, index_page(pages))
    return pages


def _draw(base: Path, result: RunResult, problem_folder: Path, max_states: int, used: set[Path]) -> RunGraph:
    trace_path = trace_of(base, result)
    if trace_path is None and result.trace_file and not inside(base, result.trace_file):
        return RunGraph(result, None, "its trace_file points outside the run folder; not read")
    if trace_path is None:
        return RunGraph(result, None, "no trace in the run folder (the run ended before writing one)")
    model = result.model.rsplit("/", 1)[-1].removesuffix(".jsonl") if result.model else ""
    name = slug(result.planner + (f"-{model}" if model else "") + f"-s{result.seed}")
    target = problem_folder / f"{name}.svg"
    copy = 1
    while target in used:  # the same run in two run folders: keep both pictures
        copy += 1
        target = target.with_name(f"{name}-{copy}.svg")
    used.add(target)
    try:
        written = draw_trace(load_trace(trace_path), target, max_states, wmq=result.wmq)
    except QplanError as exc:
        return RunGraph(result, None, str(exc))
    note = None if not written.dot_missing else "Graphviz 'dot' is missing: only the layout source was written"
    return RunGraph(result, written.path, note)


def _svg_inline(path: Path) -> str:
    text = path.read_text()
    start = text.find("<svg")
    return text[start:] if start >= 0 else ""


def problem_page(problem: str, runs: list[RunGraph], folder: Path) -> str:
    figures = []
    for run in runs:
        caption = f"<figcaption><b>{html.escape(run.label)}</b>: {html.escape(run.summary)}</figcaption>"
        if run.image is not None and run.image.suffix == ".svg":
            body = _svg_inline(run.image)
        elif run.image is not None:
            rel = os.path.relpath(run.image, folder)
            body = f'<p>{html.escape(run.note or "")}: <a href="{html.escape(rel)}">{html.escape(rel)}</a></p>'
        else:
            body = f"<p>{html.escape(run.note or 'no picture')}</p>"
        figures.append(f'<figure class="run-graph">{caption}{body}</figure>')
    return (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>{html.escape(problem)}</title>'
            f"<style>{STYLE}</style></head><body><h1>{html.escape(problem)}: explored graphs</h1>"
            f"<p>One picture per run; hover over a state for its facts, over an edge for what it changed. "
            f'<a href="index.html">All problems</a></p><div class="runs">{"".join(figures)}</div></body></html>\n')


def index_page(pages: GraphPages) -> str:
    rows = []
    for problem, group in pages.problems().items():
        link = f'<a href="{html.escape(pages.page(problem).name)}">{html.escape(problem)}</a>'
        runs = "; ".join(f"{html.escape(r.label)}: {html.escape(r.summary)}" for r in group)
        rows.append(f"<tr><td>{link}</td><td>{runs}</td></tr>")
    return (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>explored graphs</title>'
            f"<style>{STYLE}</style></head><body><h1>Explored graphs</h1>"
            f"<table><thead><tr><th>problem</th><th>runs</th></tr></thead><tbody>{''.join(rows)}</tbody></table>"
            f"</body></html>\n")


def report_section(pages: GraphPages, html_file: Path) -> str:
    """The HTML report's section: per problem, a thumbnail per planner, linked to its page."""
    here = html_file.resolve().parent

    def rel(path: Path) -> str:
        return html.escape(os.path.relpath(path.resolve(), here))

    rows = []
    for problem, group in pages.problems().items():
        cells = []
        for run in group:
            if run.image is not None and run.image.suffix == ".svg":
                picture = (f'<a href="{rel(run.image)}"><img class="thumb graph" style="max-width:100%;max-height:200px" alt="{html.escape(run.label)}" '
                           f'src="{rel(run.image)}"></a>')
            else:
                picture = html.escape(run.note or "no picture")
            cells.append(f'<div style="text-align:left;flex:0 1 320px;min-width:0"><b>{html.escape(run.label)}</b><br>'
                         f"{html.escape(run.summary)}<br>{picture}</div>")
        page = f'<a href="{rel(pages.page(problem))}">{html.escape(problem)}</a>'
        # The runs of a problem wrap onto more lines instead of widening the table past the window.
        rows.append(f'<tr><td style="overflow-wrap:anywhere;max-width:14em">{page}</td><td><div style="display:flex;'
                    f'flex-wrap:wrap;gap:.8em">{"".join(cells)}</div></td></tr>')
    missing = ("<p>Graphviz 'dot' was not installed: only layout sources (.dot) were written.</p>"
               if pages.dot_missing else "")
    return (f'<section id="graphs"><h2>Explored graphs</h2><p>Each problem links to a page with its planners '
            f'side by side (<a href="{rel(pages.index)}">all problems</a>).</p>{missing}'
            f"<table><tbody>{''.join(rows)}</tbody></table></section>")
