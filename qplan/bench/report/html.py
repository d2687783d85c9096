"""The self-contained HTML report: run details, the results table with a key to its columns,
the paper's rows set apart, and the figures inlined with captions that say what they show."""

from __future__ import annotations

import base64
import html
import json
import os
from pathlib import Path

from qplan.bench.report.metrics import Row
from qplan.bench.report.tables import as_lists, columns, with_budget

STYLE = (
    "body{font-family:system-ui,sans-serif;margin:2em auto;max-width:1200px;color:#222;line-height:1.4}"
    "table{border-collapse:collapse;font-size:13px;margin:0.5em 0}"
    "td,th{border:1px solid #ccc;padding:3px 8px;text-align:right;vertical-align:top}th{background:#f0f0f0}"
    "td.l,th.l{text-align:left}tr.paper td{background:#fbf6e6;font-style:italic;color:#555}"
    "tr.sep td{background:#eee3bf;font-weight:bold;text-align:left;border-top:3px solid #b59b45}"
    "table.details td{text-align:left}table.details th{text-align:left;width:11em}"
    "code{font-size:12px;background:#f6f6f6;padding:1px 3px}dl.key{font-size:13px;columns:2}"
    "dl.key dt{font-weight:bold;float:left;clear:left;margin-right:0.5em}dl.key dd{margin:0 0 0.3em 0}"
    "figure{display:inline-block;margin:1em 1em 1em 0;vertical-align:top;max-width:580px}"
    "img{max-width:580px;border:1px solid #ddd}figcaption{font-size:13px;color:#444}"
    # The results table has twenty-odd columns: it scrolls inside the page's width, the page not.
    "div.wide{overflow-x:auto}"
)
LEFT = ("domain", "planner", "model")


def _e(value: object) -> str:
    return html.escape(str(value))


MANY_PATHS = 6  # more problem files than this in a command are summed up, the list folded away


def _command(words: list[str]) -> str:
    """The command as typed, with a long run of problem files (a shell glob) said in a few
    words ("87 problems under domains/blocksworld") and listed behind a fold."""
    out, folded, run = [], [], []

    def flush() -> None:
        if len(run) > MANY_PATHS:
            common = os.path.commonpath(run) if all(not w.startswith("-") for w in run) else ""
            where = f" under {common}" if common and common not in run else ""
            out.append(f"[{len(run)} problems{where}]")
            folded.append(run[:])
        else:
            out.extend(run)
        run.clear()

    for word in words:
        if word.endswith((".pddl", ".json")) and not word.startswith("-"):
            run.append(word)
        else:
            flush()
            out.append(word)
    flush()
    text = f"<code>{_e(' '.join(out))}</code>"
    for paths in folded:
        text += (f"<details><summary>the {len(paths)} problem files</summary><code>"
                 + "<br>".join(_e(p) for p in paths) + "</code></details>")
    return text


def details_section(details: list[dict]) -> str:
    """One block per run folder: how it was run, when, with what."""
    if not details:
        return "<p>No run.json beside these results: how they were run is not recorded.</p>"
    blocks = []
    for d in details:
        sessions = d.get("sessions") or []
        command = sessions[-1].get("command") if sessions else None
        ended = [s.get("ended") for s in sessions if s.get("ended")]
        versions = d.get("versions") or {}
        rows = [
            ("folder", f"<code>{_e(d.get('folder', ''))}</code>"),
            ("command", _command(command) if command else "-"),
            ("date", _e(f"started {d.get('created', '?')}" + (f", last session ended {ended[-1]}" if ended else ""))),
            ("planners", _e(", ".join(d.get("planners") or []))),
            ("model", _e(d.get("model") or "none (no LLM planner)")),
            ("budget", _e(d.get("budget", "-")) + " world-model queries, accounting " + _e(d.get("accounting", "-"))),
            ("seeds", _e(", ".join(map(str, d.get("seeds") or [])))),
            ("decision limit", _e(d.get("max_steps", "-"))),
            ("planner options", _e(json.dumps(d.get("planner_options") or {}, sort_keys=True))),
            ("runs", _e(d.get("runs", "-"))),
            ("versions", _e(", ".join(f"{k} {v}" for k, v in sorted(versions.items())))),
        ]
        body = "".join(f"<tr><th>{k}</th><td>{v}</td></tr>" for k, v in rows)
        blocks.append(f'<table class="details">{body}</table>')
    return "".join(blocks)


def results_table(rows: list[Row], reference: bool) -> str:
    cols = columns(with_budget(rows))
    names = [name for name, _, _ in cols]
    head = "".join(f'<th class="{"l" if n in LEFT else ""}" title="{_e(m)}">{_e(t)}</th>' for n, t, m in cols)
    values = as_lists(rows, reference)
    out = []
    for index, row_values in enumerate(values):
        paper = index >= len(rows)
        if paper and index == len(rows):
            out.append(f'<tr class="sep"><td colspan="{len(cols)}">The paper\'s published figures '
                       "(GPT-4-turbo; success within 20 WMQ)</td></tr>")
        cells = "".join(f'<td class="{"l" if n in LEFT else ""}">{_e(v)}</td>' for n, v in zip(names, row_values,
                                                                                              strict=True))
        out.append(f'<tr class="{"paper" if paper else "run"}">{cells}</tr>')
    return (f"<div class=\"wide\"><table class=\"results\"><thead><tr>{head}</tr></thead>"
            f"<tbody>{''.join(out)}</tbody></table></div>")


def column_key(rows: list[Row]) -> str:
    items = "".join(f"<dt>{_e(t)}</dt><dd>{_e(m)}</dd>" for _, t, m in columns(with_budget(rows)))
    return f'<dl class="key">{items}</dl>'


def figures(images: list[Path], reference: bool = False) -> str:
    from qplan.bench.report.plots import figure_caption

    out = []
    for path in images:
        if path.suffix != ".png":
            continue
        data = base64.b64encode(path.read_bytes()).decode()
        caption = figure_caption(path.stem, reference)
        out.append(f'<figure><img alt="{_e(caption)}" src="data:image/png;base64,{data}">'
                   f"<figcaption>{_e(caption)}</figcaption></figure>")
    return "".join(out)


def _classical_note(rows: list[Row], reference: bool) -> str:
    from qplan.bench.report.reference import classical_search
    from qplan.bench.report.tables import CLASSICAL_NOTE

    return f"<p>{_e(CLASSICAL_NOTE)}</p>" if reference and any(classical_search(r.planner) for r in rows) else ""


def page(rows: list[Row], images: list[Path], reference: bool, title: str = "qplan report",
         details: list[dict] | None = None, extra: str = "") -> str:
    """One page, no external references: run details, the table with its column key, the
    figures inlined as data URIs with captions, and ``extra`` (the explored-graphs section)."""
    return (f"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{_e(title)}</title>"
            f"<style>{STYLE}</style></head><body><h1>{_e(title)}</h1>"
            f"<h2>How these runs were made</h2>{details_section(details or [])}"
            "<h2>Results</h2><p>Success means the goal was reached within the WMQ budget. "
            "One row per domain, planner and model" + (" and budget" if len({r.budget for r in rows}) > 1 else "")
            + ("; the shaded rows below the bar are the paper's figures, not runs of yours." if reference else ".")
            + f"</p>{results_table(rows, reference)}{_classical_note(rows, reference)}"
            f"<h3>Columns</h3>{column_key(rows)}"
            f"<h2>Figures</h2>{figures(images, reference) or '<p>No figures were drawn.</p>'}{extra}</body></html>\n")
