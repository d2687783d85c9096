"""qplan report --graphs: a picture per run, a page per problem, linked from the HTML report,
and the whole thing rendered by a real browser (headless Chromium) where one is installed."""

import json
import os
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from html.parser import HTMLParser
from pathlib import Path

import pytest
from typer.testing import CliRunner

from qplan.bench.report.graph import dot_available
from qplan.cli.main import app
from qplan.llm.fake import scripted
from tests.bench_helpers import plan_reply, problem_folder
from tests.planner_helpers import valid_in

runner = CliRunner()
PLANNERS = ("boomerang", "toi-bfs", "classical")


def reply(messages):
    """Boomerang gets a one-action plan; ToI proposes the first listed actions and rates maybe."""
    system, prompt = messages[0]["content"], messages[-1]["content"]
    if "judge how promising" in system:
        return "Rating: maybe"
    if "Number of Actions:" in prompt:
        k = int(prompt.split("Number of Actions:")[1].split()[0])
        return "Actions: " + ", ".join(valid_in(prompt)[:k])
    return plan_reply(messages)


class Links(HTMLParser):
    def __init__(self):
        super().__init__()
        self.hrefs, self.imgs = [], []

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "a" and "href" in attrs:
            self.hrefs.append(attrs["href"])
        if tag == "img" and "graph" in (attrs.get("class") or "").split():
            self.imgs.append(attrs["src"])


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    """A real bench of three planners on two problems, reported with --graphs and --html (once per module)."""
    tmp_path = tmp_path_factory.mktemp("graph-report")
    if not dot_available():
        pytest.skip("Graphviz 'dot' is not installed (apt-get install graphviz; make install does)")
    folder = problem_folder(tmp_path, count=2)
    scripted("graphs").default = reply
    out = runner.invoke(app, ["bench", str(folder), "--planner", ",".join(PLANNERS), "--model", "fake/graphs",
                              "--max-steps", "3", "--cache", "off", "--out", str(tmp_path / "run")])
    assert out.exit_code == 0, out.stderr
    graphs, page = tmp_path / "graphs", tmp_path / "html" / "report.html"
    out = runner.invoke(app, ["report", str(tmp_path / "run"), "--graphs", str(graphs), "--html", str(page),
                              "--format", "json"])
    assert out.exit_code == 0, out.stderr
    assert f"wrote 6 graphs to {graphs}" in out.stderr
    return tmp_path, graphs, page


def test_report_writes_a_graph_per_run_and_a_page_per_problem(report):
    tmp_path, graphs, page = report
    results = [json.loads(line) for line in (tmp_path / "run" / "results.jsonl").read_text().splitlines()]
    assert len(results) == 6
    pictures = sorted(graphs.glob("*/*.svg"))
    assert len(pictures) == 6
    for svg in pictures:
        ET.parse(svg)  # well-formed
    problems = sorted({f"{r['domain']}/{r['problem']}" for r in results})
    pages = sorted(p.name for p in graphs.glob("*.html"))
    assert len(pages) == len(problems) + 1 and "index.html" in pages
    for problem in problems:
        html = (graphs / (re.sub(r"[^A-Za-z0-9.-]+", "_", problem.removesuffix(".pddl")) + ".html")).read_text()
        # the planners side by side, each with its own inline drawing and its counts
        assert html.count('<figure class="run-graph">') == len(PLANNERS) and html.count("<svg") == len(PLANNERS)
        for r in (r for r in results if r["problem"] == problem):
            assert f"<b>{r['planner']}" in html and f"WMQ {r['wmq']}" in html
    text = page.read_text()
    links = Links()
    links.feed(text)
    assert len(links.imgs) == 6
    for ref in links.imgs + [h for h in links.hrefs if not h.startswith("#")]:
        assert (page.parent / ref).resolve().is_file(), ref
    assert sum(h.endswith(".html") and "index" not in h for h in links.hrefs) == len(problems)


CHECK = """<script>
window.addEventListener('load', () => {
  const imgs = [...document.querySelectorAll('img.graph')];
  const shown = imgs.filter(i => i.complete && i.naturalWidth > 0 && i.getBoundingClientRect().width > 0);
  const svgs = [...document.querySelectorAll('figure.run-graph svg')];
  const drawn = svgs.filter(s => s.getBoundingClientRect().width > 0 && s.querySelectorAll('g.edge, g.node').length > 0);
  const out = document.createElement('pre');
  out.id = 'graph-check';
  out.textContent = JSON.stringify({imgs: imgs.length, shown: shown.length, svgs: svgs.length, drawn: drawn.length});
  document.body.appendChild(out);
});
</script>"""


def rendered(browser: str, page: Path, tmp_path: Path) -> dict:
    """Open ``page`` (plus a checking script) in headless Chromium and read what it found."""
    probe = page.with_name(page.stem + "-probe.html")
    probe.write_text(page.read_text().replace("</body>", CHECK + "</body>"))
    out = subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu", "--allow-file-access-from-files",
                          f"--user-data-dir={tmp_path / 'chromium-profile'}", "--virtual-time-budget=5000",
                          "--dump-dom", probe.as_uri()], capture_output=True, text=True, timeout=120)
    found = re.search(r'<pre id="graph-check">(.*?)</pre>', out.stdout)
    assert found, f"Chromium gave no result: {out.stderr[-500:]}"
    return json.loads(found.group(1).replace("&quot;", '"'))


def chromium() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        if shutil.which(name):
            return shutil.which(name)
    pytest.skip("headless Chromium is not installed (apt-get install chromium; make install does)")


@pytest.mark.slow
def test_the_html_report_and_the_problem_pages_render_their_graphs_in_chromium(report, tmp_path):
    browser = chromium()
    _, graphs, page = report
    main = rendered(browser, page, tmp_path)
    assert main["imgs"] == 6 and main["shown"] == 6
    for problem_page in sorted(graphs.glob("*.html")):
        if problem_page.name == "index.html" or problem_page.stem.endswith("-probe"):
            continue
        seen = rendered(browser, problem_page, tmp_path)
        assert seen["svgs"] == len(PLANNERS) and seen["drawn"] == len(PLANNERS), problem_page


def test_report_graphs_without_dot_write_layout_sources_and_say_so_once(report):
    tmp_path, _, _ = report
    empty = tmp_path / "no-programs"
    empty.mkdir()
    env = {**os.environ, "PATH": str(empty), "PYTHONPATH": str(Path(__file__).resolve().parents[1])}
    out = subprocess.run([sys.executable, "-m", "qplan", "report", str(tmp_path / "run"), "--graphs",
                          str(tmp_path / "g2"), "--format", "csv"], capture_output=True, text=True, env=env, timeout=120)
    lines = [line for line in out.stderr.splitlines() if line.strip()]
    assert out.returncode == 0 and len(lines) == 1, out.stderr
    assert "Graphviz 'dot' is not installed" in lines[0]
    assert len(list((tmp_path / "g2").glob("*/*.dot"))) == 6 and not list((tmp_path / "g2").glob("*/*.svg"))
    page = next(p for p in (tmp_path / "g2").glob("*.html") if p.name != "index.html").read_text()
    assert "only the layout source was written" in page and ".dot" in page


WIDTH_CHECK = """<script>
window.addEventListener('load', () => {
  const out = document.createElement('pre');
  out.id = 'width-check';
  out.textContent = String(document.documentElement.scrollWidth);
  document.body.appendChild(out);
});
</script>"""


def test_the_explored_graphs_table_fits_a_1280_pixel_window(tmp_path):
    from qplan.bench.report.graph_pages import GraphPages, RunGraph, report_section
    from qplan.core.records import RunResult

    browser = chromium()
    folder = tmp_path / "graphs"
    folder.mkdir()
    runs = []
    for index in range(8):  # eight planners on one problem
        image = folder / f"run{index}.svg"
        image.write_text('<svg xmlns="http://www.w3.org/2000/svg" width="900" height="300">'
                         '<rect width="900" height="300" fill="#8ac"/></svg>')
        result = RunResult(problem="problems/a-rather-long-problem-file-name-p001.pddl", domain="blocksworld",
                           planner=f"planner-number-{index}", success=False, status="budget_exhausted", wmq=20,
                           budget=20)
        runs.append(RunGraph(result, image))
    page = tmp_path / "report.html"
    section = report_section(GraphPages(folder, runs, dot_missing=False), page)
    page.write_text(f"<!DOCTYPE html><html><head><meta charset='utf-8'></head><body>{section}{WIDTH_CHECK}"
                    "</body></html>")
    out = subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu", "--allow-file-access-from-files",
                          "--window-size=1280,900", f"--user-data-dir={tmp_path / 'profile'}",
                          "--virtual-time-budget=5000", "--dump-dom", page.as_uri()],
                         capture_output=True, text=True, timeout=120)
    found = re.search(r'<pre id="width-check">(\d+)</pre>', out.stdout)
    assert found, out.stderr[-500:]
    assert int(found.group(1)) <= 1280
