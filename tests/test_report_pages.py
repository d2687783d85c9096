"""The HTML report page and the explored-graph pages, built from result and trace files."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from qplan.bench.report.graph_pages import draw_runs, report_section
from qplan.bench.report.html import page
from qplan.bench.report.metrics import table
from qplan.bench.results import load_results

OLD = Path(__file__).resolve().parent / "data" / "run_before_driver"


def test_the_page_holds_details_the_table_its_key_and_no_outside_reference(tmp_path):
    rows = table(load_results([OLD]))
    manifest = json.loads((OLD / "run.json").read_text())
    html = page(rows, [], reference=False, details=[{"folder": "old", **manifest}])
    assert html.startswith("<!DOCTYPE html>") and " ".join(manifest["sessions"][-1]["command"]) in html
    assert html.count("<tr class=\"run\">") == len(rows) == 4  # two domains x two planners
    assert '<dl class="key">' in html and "http://" not in html and "https://" not in html


def test_graph_pages_draw_every_run_with_a_trace_and_link_them(tmp_path):
    folder = tmp_path / "run"
    shutil.copytree(OLD, folder)
    pages = draw_runs([folder], tmp_path / "graphs")
    assert len(pages.runs) == 6
    assert len(pages.problems()) == 3  # three problems, two planners each
    drawn = [run for run in pages.runs if run.image is not None]
    assert drawn and all(run.image.is_file() for run in drawn)
    section = report_section(pages, tmp_path / "report.html")
    for problem in pages.problems():
        assert pages.page(problem).name in section
