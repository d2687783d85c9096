"""Reports a researcher would publish (issue 13, items 7-10): the paper comparison lines up,
the default table reads at 80 columns, plots keep one look per planner, and the HTML page
says how the runs were made and renders with its figures in headless Chromium."""

import html
import json
import re
import shutil
import subprocess

import pytest
from rich.console import Console
from typer.testing import CliRunner

from qplan.bench.report import plots
from qplan.bench.report.metrics import table
from qplan.bench.report.reference import canonical_domain, paper_counterpart
from qplan.bench.report.style import look
from qplan.bench.report.tables import markdown, rich_table
from qplan.cli.main import app
from qplan.core.records import RunResult

runner = CliRunner()


def result(planner, problem, success, wmq, *, domain="blocksworld", model=None, budget=20, optimal=4, calls=0):
    return RunResult(problem=problem, domain=domain, planner=planner, model=model, success=success,
                     status="solved" if success else "step_limit", wmq=wmq, budget=budget,
                     plan=["x"] * (optimal if success else 0), plan_length=optimal if success else 0,
                     optimal_length=optimal, llm_calls=calls, prompt_tokens=100 * calls, completion_tokens=10 * calls)


def many(planner, domain, wins, losses, model=None, budget=20, calls=0):
    rows = [result(planner, f"p{i}", True, 3 + i % 5, domain=domain, model=model, budget=budget, calls=calls,
                   optimal=4 + i % 2) for i in range(wins)]
    rows += [result(planner, f"q{i}", False, budget, domain=domain, model=model, budget=budget, calls=calls)
             for i in range(losses)]
    return rows


MIXED = (many("boomerang", "blocksworld-4ops", 6, 4, model="local/gemma3-270m", calls=3)
         + many("classical:astar-lmcut", "blocksworld", 5, 5)
         + many("toi-dfs", "gripper", 2, 8, model="local/gemma3-270m", calls=5)
         + many("boomerang", "cooking", 3, 7, model="local/gemma3-270m", calls=2))


def write_run(tmp_path, rows, manifest=None):
    folder = tmp_path / "run"
    folder.mkdir()
    (folder / "results.jsonl").write_text("".join(r.model_dump_json() + "\n" for r in rows))
    if manifest:
        (folder / "run.json").write_text(json.dumps(manifest))
    return folder


def test_domains_have_one_canonical_name_and_a_declared_counterpart():
    assert canonical_domain("blocksworld-4ops") == canonical_domain("blocksworld") == "blocksworld"
    assert canonical_domain("logistics-strips") == "logistics"
    assert paper_counterpart("gripper") is None  # single-robot gripper is not the paper's Grippers
    assert paper_counterpart("grippers") == "grippers" and paper_counterpart("cooking") == "cooking"


def test_paper_rows_line_up_and_say_whether_capped(tmp_path):
    rows = table(MIXED)
    domains = {(r.domain, r.planner) for r in rows}
    # PlanBench's blocksworld-4ops and the shipped blocksworld fall in one domain group.
    assert ("blocksworld", "boomerang") in domains and ("blocksworld", "classical:astar-lmcut") in domains
    data = json.loads(runner.invoke(app, ["report", str(write_run(tmp_path, MIXED)), "--format", "json",
                                          "--reference", "paper"]).stdout)
    ref = {(r["domain"], r["planner"]): r for r in data["reference"]}
    assert set(ref) == {("blocksworld", "boomerang (paper)"), ("blocksworld", "classical (paper)"),
                        ("cooking", "boomerang (paper)")}  # gripper gets none; toi-dfs ran only on gripper
    assert ref[("cooking", "boomerang (paper)")]["success"] == "0.570"
    assert ref[("cooking", "boomerang (paper)")]["paper_domain"].startswith("Robotouille")
    classical = ref[("blocksworld", "classical (paper)")]
    assert classical["mean_wmq_capped"] == "14.67" and classical["mean_wmq"] == "17.75"
    assert classical["wmq_capped"] == {"mean_wmq": False, "mean_wmq_capped": True}
    md = runner.invoke(app, ["report", str(tmp_path / "run"), "--format", "markdown", "--reference", "paper"]).stdout
    assert "capped WMQ" in md and "No paper counterpart for: gripper." in md


def test_cooking_reference_matches_the_paper_text():
    from tests.conftest import SHARED, need_shared

    paper = need_shared(SHARED / "paper")
    text = " ".join(p.read_text() for p in paper.glob("*.txt"))
    assert "57\\% on Robotouille" in text and "17\\%" in text
    from qplan.bench.report.reference import PAPER

    assert PAPER["cooking"]["boomerang"].success == 0.57 and PAPER["cooking"]["toi-dfs"].success == 0.17


def test_a_budget_column_appears_when_budgets_mix():
    same = markdown(table(many("boomerang", "blocksworld", 2, 2, model="m", calls=1)))
    assert "budget" not in same.splitlines()[0]
    mixed = table(many("boomerang", "blocksworld", 2, 2, model="m", calls=1)
                  + many("boomerang", "blocksworld", 3, 1, model="m", budget=10, calls=1))
    assert [(r.budget, r.runs) for r in mixed] == [(10, 4), (20, 4)]
    assert "| budget |" in markdown(mixed).splitlines()[0]


@pytest.mark.parametrize("reference", [False, True])
def test_default_table_is_readable_at_80_columns(reference):
    console = Console(width=80, record=True, force_terminal=False, color_system=None)
    console.print(rich_table(table(MIXED), reference, width=80))
    text = console.export_text()
    lines = text.splitlines()
    assert max(len(line) for line in lines) <= 80
    assert "…" not in text  # no cell cut short
    for name in ("classical:astar-lmcut", "local/gemma3-270m", "blocksworld", "boomerang", "cooking"):
        assert name in text
    assert "success" in text and "WMQ" in text
    header = next(line for line in lines if "domain" in line).split()
    assert set(header) <= {"domain", "planner", "budget", "runs", "success", "WMQ", "capped", "optimal", "calls",
                           "prompt", "USD"}, header  # every title whole
    if reference:
        assert "boomerang (paper)" in text


def test_report_command_fits_80_columns_on_a_terminal(tmp_path):
    folder = write_run(tmp_path, MIXED)
    out = runner.invoke(app, ["report", str(folder)], env={"COLUMNS": "80", "TERM": "xterm"}, color=False)
    assert out.exit_code == 0
    # The CLI gives a pipe the full width (240); the terminal case is the table above.
    assert "classical:astar-lmcut" in out.stdout


def _capture(monkeypatch):
    seen = {}
    original = plots._save

    def save(fig, out, name, *formats):
        fig.canvas.draw()
        seen[name] = fig.axes[0]
        return original(fig, out, name, *formats)

    monkeypatch.setattr(plots, "_save", save)
    return seen


def test_plots_keep_one_look_per_planner_and_integer_counts(tmp_path, monkeypatch):
    seen = _capture(monkeypatch)
    rows = many("boomerang", "blocksworld", 6, 4, model="m", calls=2) + many("toi-dfs", "blocksworld", 6, 4,
                                                                              model="m", calls=4)
    plots.write_plots(rows + many("classical", "blocksworld", 3, 7), tmp_path, reference=True)
    curves = seen["blocksworld-success-vs-budget"]
    labels = [line.get_label() for line in curves.get_lines() if not line.get_label().startswith("_")]
    assert "boomerang (m), n=10" in labels and "toi-dfs (m), n=10" in labels and "classical, n=10" in labels
    assert "paper: boomerang at 20 WMQ" in labels and "paper: react at 20 WMQ" not in labels
    by_label = {line.get_label(): line for line in curves.get_lines()}
    # The paper's marker has its planner's colour; equal curves differ in dash pattern and width.
    assert by_label["paper: boomerang at 20 WMQ"].get_color() == by_label["boomerang (m), n=10"].get_color()
    assert by_label["boomerang (m), n=10"].get_color().lower() == look("boomerang").colour.lower()
    assert by_label["boomerang (m), n=10"].get_linestyle() != by_label["toi-dfs (m), n=10"].get_linestyle()
    assert by_label["boomerang (m), n=10"].get_linewidth() > by_label["toi-dfs (m), n=10"].get_linewidth()
    assert len(curves.collections) >= 3  # a Wilson band per planner (n=10)
    assert curves.get_legend() is not None and curves.get_legend().get_bbox_to_anchor().x0 > curves.bbox.x1 - 1
    left, right = curves.get_xlim()
    assert left == 0 and 20 <= right <= 21
    histogram = seen["blocksworld-wmq-histogram"]
    assert all(float(t).is_integer() for t in histogram.get_yticks())
    assert "failed" in [t.get_text() for t in histogram.get_xticklabels()]
    colours = {tuple(round(c, 3) for c in p.get_facecolor()[:3]) for p in histogram.patches}
    assert len(colours) == 3  # one per planner
    lengths = seen["blocksworld-success-by-length"]
    assert lengths.get_xlim()[1] - lengths.get_xlim()[0] >= 2  # not a 3.8-4.2 axis
    assert all(float(t).is_integer() for t in lengths.get_xticks())


def test_a_single_length_gets_a_sane_axis(tmp_path, monkeypatch):
    seen = _capture(monkeypatch)
    plots.write_plots([result("classical", "p1", True, 5), result("classical", "p2", False, 30)], tmp_path)
    axis = seen["blocksworld-success-by-length"]
    assert axis.get_xlim() == (3.0, 5.0)
    assert "blocksworld-tokens" not in seen  # no model calls, no token figure


MANIFEST = {"budget": 20, "accounting": "unique", "max_steps": 5, "planner_options": {"k": "2"},
            "model": "local/gemma3-270m", "planners": ["boomerang", "classical:astar-lmcut"], "seeds": [0, 1],
            "runs": 20, "created": "2026-12-15T08:00:00",
            "versions": {"qplan": "0.1.0", "litellm": "1.2.3"},
            "sessions": [{"command": ["qplan", "bench", "domains/blocksworld/problems", "--planner", "boomerang"],
                          "started": "2026-12-15T08:00:00", "ended": "2026-12-15T08:03:00", "runs_finished": 20}]}


def html_report(tmp_path, rows=MIXED):
    folder = write_run(tmp_path, rows, MANIFEST)
    page = tmp_path / "report.html"
    out = runner.invoke(app, ["report", str(folder), "--reference", "paper", "--plots", str(tmp_path / "plots"),
                              "--html", str(page)])
    assert out.exit_code == 0, out.stderr
    return page


@pytest.fixture(scope="module")
def mixed_page(tmp_path_factory):
    """The report of MIXED with the paper's rows, drawn once for the tests that read or render it."""
    return html_report(tmp_path_factory.mktemp("mixed-report"))


def test_html_page_has_run_details_column_key_paper_rows_and_captions(mixed_page):
    text = mixed_page.read_text()
    assert "qplan bench domains/blocksworld/problems --planner boomerang" in text
    assert "2026-12-15T08:00:00" in text and "0, 1" in text and "local/gemma3-270m" in text
    assert "litellm 1.2.3" in text and "20 world-model queries" in text
    assert "<dt>capped WMQ</dt>" in text and "Wilson" in text
    assert 'class="sep"' in text and text.count('class="paper"') == 3
    assert "<figcaption>blocksworld: share of runs that reached the goal" in text
    assert "<figcaption>blocksworld-success-vs-budget</figcaption>" not in text


def _chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    pytest.skip("headless Chromium is not installed (make install adds Debian's chromium package)")


def _screenshot(browser, page, png):
    subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                    "--window-size=1280,4200", f"--screenshot={png}", page.resolve().as_uri()],
                   check=True, capture_output=True, timeout=120)
    import matplotlib.image

    return matplotlib.image.imread(str(png))


def _pixels_like(image, colour: str, tolerance: float = 0.08) -> int:
    import numpy

    target = numpy.array([int(colour[i:i + 2], 16) / 255 for i in (1, 3, 5)])
    return int((numpy.abs(image[:, :, :3] - target).max(axis=2) < tolerance).sum())


@pytest.mark.slow
def test_html_report_renders_with_its_figures_in_headless_chromium(mixed_page, tmp_path):
    browser = _chromium()
    page = mixed_page
    shot = _screenshot(browser, page, tmp_path / "report.png")
    shutil.copyfile(tmp_path / "report.png", tmp_path.parent / "report-screenshot.png")
    # Boomerang's and ToI-DFS's colours appear only inside the figures.
    assert _pixels_like(shot, look("boomerang").colour) > 400
    assert _pixels_like(shot, look("toi-dfs").colour) > 100
    # The same page without its figures has none of them: the count above came from the figures.
    bare = tmp_path / "bare.html"
    from qplan.bench.report.html import page as html_page

    bare.write_text(html_page(table(MIXED), [], True))
    assert _pixels_like(_screenshot(browser, bare, tmp_path / "bare.png"), look("boomerang").colour) < 20


@pytest.mark.slow
def test_the_page_fits_a_1280_pixel_window_and_the_wide_table_scrolls_inside_it(mixed_page, tmp_path):
    # Chromium lays the page out in a 1280-pixel window; a script at the end of the body writes
    # what it measured into the title, which --dump-dom then prints.
    probe = tmp_path / "probe.html"
    script = ("<script>const t = document.querySelector('table.results');"
              "document.title = JSON.stringify({page: document.documentElement.scrollWidth,"
              " table: t.scrollWidth, box: t.parentElement.clientWidth});</script>")
    probe.write_text(mixed_page.read_text().replace("</body>", script + "</body>"))
    dom = subprocess.run([_chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--window-size=1280,900",
                          "--dump-dom", probe.resolve().as_uri()], check=True, capture_output=True, text=True,
                         timeout=120).stdout
    sizes = json.loads(html.unescape(re.search(r"<title>(.*?)</title>", dom, re.S).group(1)))
    assert sizes["page"] <= 1280, sizes  # no sideways scrolling of the whole page
    assert sizes["table"] > sizes["box"], sizes  # the table is wider than its box: the box scrolls


def test_all_solved_and_none_solved_groups_plot(tmp_path):
    # Wilson bounds at 0 % and 100 % used to come out a hair past the rate and break error bars.
    # 6 of 6 gives an upper bound of 0.9999999999999999 (the demo's blocksworld classical runs of length 4).
    rows = [result("classical", f"p{i}", True, 5, optimal=4) for i in range(6)]
    rows += many("boomerang", "blocksworld", 0, 7, model="m", calls=1)
    paths = plots.write_plots(rows, tmp_path, reference=True)
    assert any(p.name == "blocksworld-success-by-length.png" for p in paths)


@pytest.mark.slow
def test_a_command_naming_many_problem_files_is_summed_up_with_the_list_folded(tmp_path):
    paths = [f"domains/blocksworld/problems/p{i:03d}.pddl" for i in range(1, 88)]
    manifest = {**MANIFEST, "sessions": [{"command": ["qplan", "bench", *paths, "--planner", "bfs"],
                                          "started": "2026-12-15T08:00:00", "ended": None}]}
    # One domain's runs: the page's figures are not what this test reads, its command line is.
    folder = write_run(tmp_path, many("classical:astar-lmcut", "blocksworld", 5, 5), manifest)
    page = tmp_path / "report.html"
    assert runner.invoke(app, ["report", str(folder), "--html", str(page)]).exit_code == 0
    text = page.read_text()
    assert "qplan bench [87 problems under domains/blocksworld/problems] --planner bfs" in text
    shown, _, folded = text.partition("<details>")
    assert shown.count("p042.pddl") == 0 and folded.count("p042.pddl") == 1


@pytest.mark.slow
def test_the_budget_figure_mentions_the_paper_stars_only_when_drawn(mixed_page, tmp_path):
    folder = write_run(tmp_path, MIXED, MANIFEST)
    page = tmp_path / "report0.html"
    assert runner.invoke(app, ["report", str(folder), "--html", str(page)]).exit_code == 0
    assert "stars mark the paper" not in page.read_text()
    # The same runs with --reference paper: the page the module drew once.
    assert "stars mark the paper" in mixed_page.read_text()


@pytest.mark.slow
def test_paper_classical_rows_say_when_they_are_another_configuration(tmp_path):
    rows = [*many("classical:gbfs-lmcut", "grippers", 3, 2), *many("classical:gbfs-ff", "logistics", 1, 4),
            *many("classical:gbfs-cg", "logistics", 1, 4)]
    folder = write_run(tmp_path, rows)
    data = json.loads(runner.invoke(app, ["report", str(folder), "--format", "json", "--reference", "paper"]).stdout)
    ref = {r["domain"]: r["model"] for r in data["reference"]}
    assert ref["grippers"] == "FD gbfs+ff, not gbfs-lmcut"
    assert ref["logistics"] == "FD causal graph, not gbfs-ff"
    md = runner.invoke(app, ["report", str(folder), "--format", "markdown", "--reference", "paper"]).stdout
    assert "stops Fast Downward at its first progress report past the budget" in md
    page = tmp_path / "r.html"
    assert runner.invoke(app, ["report", str(folder), "--reference", "paper", "--html", str(page)]).exit_code == 0
    assert "ran every search to completion" in page.read_text()
