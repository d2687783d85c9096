"""Report tables in four formats, and the self-contained HTML page."""

from __future__ import annotations

import base64
import csv
import html
import io
import json
from pathlib import Path

from qplan.bench.metrics import Row
from qplan.bench.reference import PAPER, PAPER_LLM, domain_family

COLUMNS = [("domain", "domain"), ("planner", "planner"), ("model", "model"), ("budget", "budget"), ("runs", "runs"),
           ("success", "success"), ("mean_wmq", "mean WMQ"), ("median_wmq", "median WMQ"),
           ("optimality", "optimal"), ("mean_llm_calls", "LLM calls"), ("mean_prompt_tokens", "prompt tok"),
           ("mean_completion_tokens", "completion tok"), ("cost_usd", "cost USD"),
           # Over successful runs; the cost is the total action cost (the length without costs).
           ("mean_plan_length", "plan length"), ("mean_plan_cost", "plan cost")]


def cell(row: Row, name: str) -> str:
    value = getattr(row, name)
    if value is None:
        return "-" if name != "cost_usd" else "unknown"
    if name in ("success", "optimality"):
        return f"{value:.3f}"
    if name in ("mean_wmq", "median_wmq", "mean_llm_calls", "mean_plan_length", "mean_plan_cost"):
        return f"{value:.2f}"
    if name in ("mean_prompt_tokens", "mean_completion_tokens"):
        return f"{value:.0f}"
    if name == "cost_usd":
        return f"{value:.4f}"
    return str(value)


def reference_rows(rows: list[Row]) -> list[list[str]]:
    """The paper's figures for the domains and planners present in ``rows``."""
    out = []
    seen = set()
    for r in rows:
        family = domain_family(r.domain)
        planner = "classical" if r.planner.startswith("classical") else r.planner
        key = (family, planner)
        if key in seen or planner not in PAPER.get(family, {}):
            continue
        seen.add(key)
        success, wmq = PAPER[family][planner]
        calls, tokens = PAPER_LLM.get(planner, (None, None)) if family == "blocksworld" else (None, None)
        out.append([family, f"{planner} (paper)", "gpt-4-turbo" if planner != "classical" else "-", "20", "-",
                    f"{success:.3f}", "-" if wmq is None else f"{wmq:.2f}", "-", "-",
                    "-" if calls is None else f"{calls:.2f}", "-" if tokens is None else f"{tokens:.0f}", "-", "-",
                    "-", "-"])
    return out


def as_lists(rows: list[Row], reference: bool) -> list[list[str]]:
    body = [[cell(r, name) for name, _ in COLUMNS] for r in rows]
    return body + (reference_rows(rows) if reference else [])


def markdown(rows: list[Row], reference: bool = False) -> str:
    head = [title for _, title in COLUMNS]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(values) + " |" for values in as_lists(rows, reference)]
    return "\n".join(lines) + "\n"


def csv_text(rows: list[Row], reference: bool = False) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow([name for name, _ in COLUMNS])
    for r in rows:
        writer.writerow(["" if getattr(r, n) is None else getattr(r, n) for n, _ in COLUMNS])
    if reference:
        writer.writerows(reference_rows(rows))
    return buffer.getvalue()


def json_text(rows: list[Row], reference: bool = False) -> str:
    data: dict = {"rows": [r.as_dict() for r in rows]}
    if reference:
        data["reference"] = [dict(zip([n for n, _ in COLUMNS], values, strict=True)) for values in reference_rows(rows)]
    return json.dumps(data, indent=1) + "\n"


def rich_table(rows: list[Row], reference: bool = False):
    from rich.table import Table

    table = Table(*[title for _, title in COLUMNS], title="qplan report")
    for values in as_lists(rows, reference):
        table.add_row(*values)
    return table


def html_page(rows: list[Row], images: list[Path], reference: bool, title: str = "qplan report",
              extra: str = "") -> str:
    """One page, no external references: tables inline, figures as data URIs."""
    head = "".join(f"<th>{html.escape(t)}</th>" for _, t in COLUMNS)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(v)}</td>" for v in values) + "</tr>"
                   for values in as_lists(rows, reference))
    figures = []
    for path in images:
        if path.suffix == ".png":
            data = base64.b64encode(path.read_bytes()).decode()
            figures.append(f'<figure><img alt="{html.escape(path.stem)}" src="data:image/png;base64,{data}">'
                           f"<figcaption>{html.escape(path.stem)}</figcaption></figure>")
    style = ("body{font-family:sans-serif;margin:2em;color:#222}table{border-collapse:collapse;font-size:13px}"
             "td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}th{background:#f3f3f3}"
             "td:nth-child(-n+3){text-align:left}figure{display:inline-block;margin:1em}img{max-width:560px}")
    return (f"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{html.escape(title)}</title>"
            f"<style>{style}</style></head><body><h1>{html.escape(title)}</h1>"
            f"<p>Success means the goal was reached within the WMQ budget.</p>"
            f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"
            f"{''.join(figures)}{extra}</body></html>\n")
