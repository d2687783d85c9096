"""Report tables in four formats, and the self-contained HTML page."""

from __future__ import annotations

import csv
import io
import json

from qplan.bench.report.metrics import Row
from qplan.bench.report.reference import (
    DOMAINS,
    PAPER_LLM,
    classical_search,
    paper_counterpart,
    paper_planner,
    paper_value,
)

# (field, title, what it means): the full table, in markdown, CSV, JSON and HTML.
COLUMNS = [
    ("domain", "domain", "canonical domain name (PlanBench's blocksworld-4ops is blocksworld)"),
    ("planner", "planner", "qplan planner; '(paper)' rows are the paper's published figures"),
    ("model", "model", "model of LLM planners; for paper rows the paper's model or classical configuration"),
    ("budget", "budget", "WMQ budget of the runs (shown when the runs mix budgets)"),
    ("runs", "runs", "runs in the group (planner x problem x seed); for paper rows its problem count"),
    ("success", "success", "share of runs that reached the goal within the WMQ budget"),
    ("success_ci", "95% CI", "Wilson 95 % interval of the success rate"),
    ("mean_wmq", "mean WMQ", "mean world-model queries per run, every query counted (uncapped)"),
    ("mean_wmq_capped", "capped WMQ", "mean WMQ with failures counted at the budget, as the paper's main text"),
    ("median_wmq", "median WMQ", "median world-model queries per run (uncapped)"),
    ("optimality", "optimal", "share of runs whose plan is as short as the known optimal plan"),
    ("mean_llm_calls", "LLM calls", "mean model calls per run"),
    ("mean_prompt_tokens", "prompt tok", "mean prompt tokens per run"),
    ("mean_completion_tokens", "completion tok", "mean completion tokens per run"),
    ("cost_usd", "cost USD", "total cost of the group; 'unknown' when any call's price is not known"),
    ("mean_plan_length", "plan length", "mean length of the plans of successful runs"),
    ("mean_plan_cost", "plan cost", "mean total action cost of those plans (the length in unit-cost domains)"),
    ("mean_world_s", "world s", "mean seconds per run inside the world model (queries, tests, descriptions)"),
    ("mean_llm_s", "llm s", "mean seconds per run waiting for the language model"),
]
# The default terminal table: what matters first, dropped from the end until it fits.
COMPACT = ["domain", "planner", "budget", "runs", "success", "mean_wmq", "mean_wmq_capped", "optimality",
           "mean_llm_calls", "mean_prompt_tokens", "cost_usd", "mean_world_s", "mean_llm_s"]
ESSENTIAL = 6  # domain, planner, budget, runs, success, mean WMQ: never dropped


def columns(with_budget: bool) -> list[tuple[str, str, str]]:
    return [c for c in COLUMNS if c[0] != "budget" or with_budget]


def cell(row: Row, name: str) -> str:
    if name == "success_ci":
        return f"{row.success_low:.2f}-{row.success_high:.2f}"
    value = getattr(row, name)
    if value is None:
        return "-" if name != "cost_usd" else "unknown"
    if name in ("success", "optimality"):
        return f"{value:.3f}"
    if name in ("mean_wmq", "median_wmq", "mean_llm_calls", "mean_wmq_capped", "mean_plan_length", "mean_plan_cost"):
        return f"{value:.2f}"
    if name in ("mean_world_s", "mean_llm_s"):
        return f"{value:.3f}"
    if name in ("mean_prompt_tokens", "mean_completion_tokens"):
        return f"{value:.0f}"
    if name == "cost_usd":
        return f"{value:.4f}"
    return str(value)


def _setting(value, rows: list[Row], counterpart: str | None) -> str:
    """The paper row's model or configuration; for Fast Downward, said plainly when it is not
    the configuration run here (the paper's best classical planner differs per domain)."""
    if value.search is None:
        return value.setting
    ran = sorted({r.planner for r in rows if paper_counterpart(r.domain) == counterpart
                  and classical_search(r.planner) is not None})
    other = [p for p in ran if classical_search(p) != value.search]
    if not other:
        return value.setting
    return f"{value.setting}, not {', '.join(p.removeprefix('classical:') for p in other)}"


CLASSICAL_NOTE = ("Classical rows: qplan stops Fast Downward at its first progress report past the budget, so "
                  "a failed run's WMQ is where it was stopped, not where the search would have ended; the "
                  "paper's mean WMQ ran every search to completion. Compare success and capped WMQ.")


def reference_entries(rows: list[Row]) -> list[dict[str, str]]:
    """The paper's figures for the domains and planners present in ``rows`` (by column name)."""
    out = []
    seen = set()
    for r in rows:
        counterpart = paper_counterpart(r.domain)
        planner = paper_planner(r.planner)
        value = paper_value(r.domain, r.planner)
        key = (counterpart, planner)
        if value is None or key in seen:
            continue
        seen.add(key)
        calls, tokens = PAPER_LLM.get(planner, (None, None)) if counterpart == "blocksworld" else (None, None)
        entry = {name: "-" for name, _, _ in COLUMNS}
        entry.update(
            domain=r.domain, planner=f"{planner} (paper)", model=_setting(value, rows, counterpart), budget="20",
            runs="600" if counterpart == "blocksworld" else "100", success=f"{value.success:.3f}",
            mean_wmq="-" if value.mean_wmq is None else f"{value.mean_wmq:.2f}",
            mean_wmq_capped="-" if value.mean_wmq_capped is None else f"{value.mean_wmq_capped:.2f}",
            mean_llm_calls="-" if calls is None else f"{calls:.2f}",
            mean_prompt_tokens="-" if tokens is None else f"{tokens:.0f}", cost_usd="-")
        out.append(entry)
    return out


def reference_rows(rows: list[Row], with_budget: bool = False) -> list[list[str]]:
    return [[e[name] for name, _, _ in columns(with_budget)] for e in reference_entries(rows)]


def with_budget(rows: list[Row]) -> bool:
    return len({r.budget for r in rows}) > 1


def as_lists(rows: list[Row], reference: bool) -> list[list[str]]:
    wb = with_budget(rows)
    body = [[cell(r, name) for name, _, _ in columns(wb)] for r in rows]
    return body + (reference_rows(rows, wb) if reference else [])


def markdown(rows: list[Row], reference: bool = False) -> str:
    head = [title for _, title, _ in columns(with_budget(rows))]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(values) + " |" for values in as_lists(rows, reference)]
    return "\n".join(lines) + "\n" + _notes(rows, reference)


def _notes(rows: list[Row], reference: bool) -> str:
    notes = []
    if reference:
        notes.append("Paper rows: success within 20 WMQ; 'mean WMQ' uncapped, 'capped WMQ' with failures "
                     "counted at 20; '-' where the paper gives no such figure.")
        if any(classical_search(r.planner) for r in rows):
            notes.append(CLASSICAL_NOTE)
        missing = sorted({r.domain for r in rows if paper_counterpart(r.domain) is None})
        if missing:
            notes.append(f"No paper counterpart for: {', '.join(missing)}.")
    return "".join(f"\n{n}\n" for n in notes)


def csv_text(rows: list[Row], reference: bool = False) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    names = [name for name, _, _ in columns(with_budget(rows))]
    writer.writerow(names)
    for r in rows:
        writer.writerow([cell(r, name) if name == "success_ci" else
                         ("" if getattr(r, name) is None else getattr(r, name)) for name in names])
    if reference:
        writer.writerows(reference_rows(rows, with_budget(rows)))
    return buffer.getvalue()


def json_text(rows: list[Row], reference: bool = False) -> str:
    data: dict = {"rows": [r.as_dict() for r in rows]}
    if reference:
        refs = []
        for entry in reference_entries(rows):
            value = paper_value(entry["domain"], entry["planner"].removesuffix(" (paper)"))
            refs.append({**entry, "wmq_capped": {"mean_wmq": False, "mean_wmq_capped": True},
                         "paper_domain": DOMAINS[paper_counterpart(entry["domain"])].paper,
                         "source": value.source if value else ""})
        data["reference"] = refs
    return json.dumps(data, indent=1) + "\n"


def rich_table(rows: list[Row], reference: bool = False, width: int | None = None):
    """The terminal table: planner and model share a cell (two lines), and the least important
    columns are left out until the table fits ``width``."""
    from rich import box
    from rich.table import Table

    wb = with_budget(rows)
    chosen = [name for name in COMPACT if name != "budget" or wb]
    titles = {name: title for name, title, _ in COLUMNS}
    body = [{**{name: cell(r, name) for name in chosen}, "planner": _stack(r.planner, r.model)} for r in rows]
    if reference:
        body += [{**e, "planner": _stack(e["planner"], e["model"])} for e in reference_entries(rows)]
    first_reference = len(rows)

    def measure(names: list[str]) -> int:
        total = 0
        for name in names:
            cells = [titles[name], *(line for b in body for line in b[name].split("\n"))]
            total += max(len(_short_title(titles[name], name)), *(len(c) for c in cells[1:]), 1) + 2
        return total - 2 + len(names) - 1  # no outer padding or edges; one separator between columns

    while width and len(chosen) > ESSENTIAL and measure(chosen) > width:
        chosen.pop()
    table = Table(box=box.SIMPLE_HEAD, pad_edge=False, show_edge=False, title="qplan report", show_lines=False)
    for name in chosen:
        table.add_column(_short_title(titles[name], name), justify="left" if name in ("domain", "planner") else "right",
                         no_wrap=True, overflow="fold")
    for index, values in enumerate(body):
        table.add_row(*[values[name] for name in chosen], end_section=index == first_reference - 1 and reference,
                      style="dim" if index >= first_reference else None)
    if reference:
        table.caption = "dim rows: the paper (success within 20 WMQ; capped WMQ counts failures at 20)"
    return table


def _stack(planner: str, model: str) -> str:
    return planner if model in ("-", "") else f"{planner}\n  {model}"


def _short_title(title: str, name: str) -> str:
    return {"mean_wmq": "WMQ", "mean_wmq_capped": "capped", "mean_llm_calls": "calls",
            "mean_prompt_tokens": "prompt", "cost_usd": "USD", "optimality": "optimal"}.get(name, title)
