"""Explored-graph pictures: what a trace recorded is what the SVG draws."""

import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from typer.testing import CliRunner

from qplan.bench.report.graph import draw_trace, explored_graph, limit, to_dot
from qplan.bench.run import RunOptions, run_planner
from qplan.cli.main import app
from qplan.domains.load import load_problem
from tests.conftest import DOMAINS
from tests.planner_helpers import PLAN, queries, run, valid_in

runner = CliRunner()
SEQ = "Reflect: ok.\nThink: ok.\nAction Sequence: "
SVG = "{http://www.w3.org/2000/svg}"
BLOCKS = "abc"
ALL_ACTIONS = ([f"pick-up({x})" for x in BLOCKS] + [f"put-down({x})" for x in BLOCKS]
               + [f"{op}({x},{y})" for op in ("stack", "unstack") for x in BLOCKS for y in BLOCKS if x != y])


def need_dot():
    from qplan.bench.report.graph import dot_available

    if not dot_available():
        pytest.skip("Graphviz 'dot' is not installed (apt-get install graphviz; make install does)")


class Drawn:
    """The groups of a Graphviz SVG by class: nodes and edges with their titles and texts."""

    def __init__(self, path: Path):
        self.root = ET.parse(path).getroot()  # raises on malformed XML
        assert self.root.tag == SVG + "svg"
        self.groups = []
        for g in self.root.iter(SVG + "g"):
            classes = set((g.get("class") or "").split())
            title = g.find(SVG + "title")
            texts = [t.text or "" for t in g.iter(SVG + "text")]
            self.groups.append((classes, g.get("id"), title.text if title is not None else "", texts))

    def having(self, *names: str):
        return [g for g in self.groups if set(names) <= g[0]]

    def caption(self) -> str:
        graph = self.having("graph")[0]
        return " ".join(graph[3])


def expected(trace):
    """What the trace itself says, computed without the graph module."""
    qs = queries(trace)
    charged = [q for q in qs if q.response.charged and q.response.ok and not q.response.cached]
    refused = {(q.query.state_id, q.query.action) for q in qs if not q.response.ok}
    repeats = {(q.query.state_id, q.query.action) for q in qs if q.response.cached}
    moves = {(q.query.state_id, q.query.action): q.response.next_state_id for q in qs if q.response.ok}
    path = [0]
    for action in trace.config.plan:
        path.append(moves[(path[-1], action)])
    return charged, refused, repeats, path


def check_drawing(trace, result, path: Path):
    charged, refused, repeats, plan_path = expected(trace)
    written = draw_trace(trace, path)
    assert written.path == path and not written.dot_missing
    svg = Drawn(path)
    wmq_edges = svg.having("edge", "wmq")
    assert len(wmq_edges) == result.wmq == len(charged)
    assert len(svg.having("node", "state")) == len(trace.states)
    # Edge titles read "s<from>->s<to>"; the first text line is the action.
    drawn_plan = {(g[2], g[3][0]) for g in svg.having("edge", "plan")}
    assert drawn_plan == {(f"s{a}->s{b}", act) for a, b, act in zip(plan_path[:-1], plan_path[1:], trace.config.plan,
                                                                 strict=True)}
    assert {g[1] for g in svg.having("node", "plan")} == {f"s{s}" for s in plan_path}
    assert svg.having("node", "goal")[0][1] == f"s{plan_path[-1]}"
    drawn_refused = {(int(re.match(r"s(\d+)->", g[2]).group(1)), g[3][0]) for g in svg.having("edge", "refused")}
    assert drawn_refused == refused
    assert all("refused (free)" in " ".join(g[3]) for g in svg.having("edge", "refused"))
    drawn_repeats = {g[2] for g in svg.having("edge", "repeat")}
    assert len(drawn_repeats) == len(repeats)
    return svg


def test_boomerang_graph_has_the_recorded_wmq_edges_states_plan_and_refusals(tmp_path):
    result, trace, _ = run(tmp_path, "boomerang", SEQ + "unstack(a,b), pick-up(b), stack(b,c)",
                           SEQ + "unstack(a,b), put-down(a)", SEQ + ", ".join(PLAN))
    assert result.success and result.invalid_queries == 1 and result.repeated_queries == 3
    need_dot()
    svg = check_drawing(trace, result, tmp_path / "boomerang.svg")
    refused = svg.having("edge", "refused")
    assert len(refused) == 1 and refused[0][3][0] == "pick-up(b)" and refused[0][2].startswith("s1->")
    # Repeats of the rollouts from the start are drawn once per transition with every query number.
    repeat_texts = [" ".join(g[3]) for g in svg.having("edge", "repeat")]
    assert any("q3" in t and "q5" in t and "(free)" in t for t in repeat_texts)
    assert "WMQ 4 (unique)" in svg.caption() and "3 repeated, 1 refused" in svg.caption()
    tooltips = [a.get("{http://www.w3.org/1999/xlink}title") for a in svg.root.iter(SVG + "a")]
    assert any(t and t.startswith("state s0 (start)") and "on(a,b)" in t for t in tooltips)


def toi_reply_with_a_refusal(messages):
    """Propose the known plan's next action and one action the state does not allow."""
    system, prompt = messages[0]["content"], messages[-1]["content"]
    if "judge how promising" in system:
        return "Rating: maybe"
    valid = valid_in(prompt)
    good = next((a for a in PLAN if a in valid), valid[0])
    bad = next(a for a in ALL_ACTIONS if a not in valid)
    return f"Actions: {good}, {bad}"


def test_toi_bfs_graph_has_the_recorded_wmq_edges_states_plan_and_refusals(tmp_path):
    result, trace, _ = run(tmp_path, "toi-bfs", default=toi_reply_with_a_refusal, k=2, beam=2)
    assert result.success and result.invalid_queries >= 1
    need_dot()
    svg = check_drawing(trace, result, tmp_path / "toi.svg")
    assert len(svg.having("edge", "refused")) == len({(q.query.state_id, q.query.action)
                                                      for q in queries(trace) if not q.response.ok})
    assert "dead end" not in " ".join(" ".join(g[3]) for g in svg.having("node", "plan"))


def test_paper_reading_refusals_that_never_reached_the_oracle_are_drawn(tmp_path):
    paper = ["unstack(a:default,b:default)", "pick-up(b)"]  # the second lacks pddlgym's suffix
    plan = ["unstack(a:default,b:default)", "put-down(a:default)", "pick-up(b:default)", "stack(b:default,c:default)"]
    result, trace, _ = run(tmp_path, "boomerang", SEQ + ", ".join(paper), SEQ + ", ".join(plan), parse="paper")
    assert result.success and result.invalid_queries == 0
    graph = explored_graph(trace)
    refused = graph.refused()
    assert [(e.source, e.action, e.queries) for e in refused] == [(1, "pick-up(b)", [])]
    need_dot()
    svg = Drawn(draw_trace(trace, tmp_path / "paper.svg").path)
    assert [g[3] for g in svg.having("edge", "refused")] == [["pick-up(b)", "refused before asking (free)"]]
    assert "1 actions refused before asking" in svg.caption()


def test_png_and_dot_outputs(tmp_path):
    result, trace, _ = run(tmp_path, "boomerang", SEQ + ", ".join(PLAN))
    dot_file = draw_trace(trace, tmp_path / "g.dot").path
    source = dot_file.read_text()
    assert source.startswith("digraph") and source.count('class="wmq plan"') == result.wmq == 4
    need_dot()
    png = draw_trace(trace, tmp_path / "g.png").path
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_missing_dot_says_so_in_one_line_and_writes_the_dot_file(tmp_path):
    result, trace, _ = run(tmp_path, "boomerang", SEQ + ", ".join(PLAN))
    trace_file = tmp_path / "trace.json"
    trace_file.write_text(trace.model_dump_json())
    empty = tmp_path / "no-programs"
    empty.mkdir()
    env = {**os.environ, "PATH": str(empty), "PYTHONPATH": str(Path(__file__).resolve().parents[1])}
    out = subprocess.run([sys.executable, "-m", "qplan", "replay", str(trace_file), "--graph", str(tmp_path / "g.svg")],
                         capture_output=True, text=True, env=env, timeout=120)
    lines = [line for line in out.stderr.splitlines() if line.strip()]
    assert out.returncode == 0 and len(lines) == 1, out.stderr
    assert "Graphviz 'dot' is not installed" in lines[0] and str(tmp_path / "g.dot") in lines[0]
    assert not (tmp_path / "g.svg").exists()
    assert (tmp_path / "g.dot").read_text().count('class="wmq plan"') == result.wmq


def test_replay_graph_cli_and_a_bad_suffix(tmp_path):
    _, trace, _ = run(tmp_path, "boomerang", SEQ + ", ".join(PLAN))
    trace_file = tmp_path / "trace.json"
    trace_file.write_text(trace.model_dump_json())
    bad = runner.invoke(app, ["replay", str(trace_file), "--graph", str(tmp_path / "g.jpg")])
    assert bad.exit_code == 2 and "must end in .svg, .png or .dot" in bad.stderr and "Traceback" not in bad.output
    need_dot()
    good = runner.invoke(app, ["replay", str(trace_file), "--graph", str(tmp_path / "g.svg")])
    assert good.exit_code == 0 and good.stderr.strip() == f"wrote {tmp_path / 'g.svg'}"
    Drawn(tmp_path / "g.svg")


def test_classical_graph_notes_that_only_counts_exist(tmp_path):
    problem = load_problem(DOMAINS / "blocksworld" / "problems" / "p001.pddl")
    result, trace = run_planner(problem, "classical", RunOptions(budget=1000))
    graph = explored_graph(trace)
    assert graph.counts_only and graph.wmq == result.wmq and not graph.edges
    source = to_dot(graph).source
    assert "reports only counts" in source and f"evaluated {result.search_stats.evaluated}" in source
    assert len(re.findall(r'->.*class="?plan"?[\s\]]', source)) == result.plan_length


def test_a_big_graph_is_folded_around_the_plan_and_says_what_was_left_out(tmp_path):
    problem = load_problem(DOMAINS / "logistics" / "problems" / "p001.pddl")
    result, trace = run_planner(problem, "bfs", RunOptions(budget=None))
    total = len(trace.states)
    assert result.success and total > 30
    graph = limit(explored_graph(trace), 20)
    assert len(graph.kept) == 20 and set(graph.plan_states) <= graph.kept
    assert f"folded: 20 of {total} states drawn" in graph.left_out and f"{total - 20} left out" in graph.left_out
    need_dot()
    svg = Drawn(draw_trace(trace, tmp_path / "big.svg", max_states=20).path)
    assert len(svg.having("node", "state")) == 20
    assert len(svg.having("edge", "plan")) == result.plan_length
    assert svg.having("node", "stub") and "folded: 20 of" in svg.caption()
    # Every drawn state hangs on the start by drawn edges.
    edges = [g[2].split("->") for g in svg.having("edge", "wmq")]
    reach, grew = {"s0"}, True
    while grew:
        grew = False
        for a, b in edges:
            if a in reach and b not in reach:
                reach.add(b)
                grew = True
    assert reach == {g[1] for g in svg.having("node", "state")}


def test_a_cooking_run_is_drawn(tmp_path):
    problem = load_problem(DOMAINS / "cooking" / "problems" / "cut_lettuces-s1.json")
    result, trace = run_planner(problem, "bfs", RunOptions(budget=60))
    graph = limit(explored_graph(trace), 10)
    assert result.status == "budget_exhausted" and len(graph.wmq_edges()) == result.wmq == 60
    assert len(trace.states) > 10 and len(graph.kept) == 10
    assert "the path to the run's last state" in graph.left_out
    need_dot()
    svg = Drawn(draw_trace(trace, tmp_path / "cook.svg", max_states=10).path)
    assert len(svg.having("node", "state")) == 10 and "not solved, WMQ 60" in svg.caption()
    assert not svg.having("node", "plan")


def test_a_classical_run_stopped_past_the_budget_has_one_status_and_wmq_in_header_and_caption(tmp_path):
    import json

    from qplan.bench.report.graph_pages import draw_runs

    problem = load_problem(DOMAINS / "logistics" / "problems" / "p001.pddl")
    result, trace = run_planner(problem, "classical", RunOptions(budget=2))
    assert result.status == "budget_exhausted" and result.wmq > 2 and not trace.queries()
    run = tmp_path / "run"
    (run / "traces").mkdir(parents=True)
    (run / "traces" / "t.json").write_text(trace.model_dump_json())
    result.trace_file = "traces/t.json"
    (run / "results.jsonl").write_text(result.model_dump_json() + "\n")
    pages = draw_runs([run], tmp_path / "g")
    graph = pages.runs[0]
    assert graph.summary.startswith(f"budget_exhausted, WMQ {result.wmq}")
    caption = explored_graph(trace, result.wmq)
    assert caption.status == "budget_exhausted" and caption.wmq == result.wmq
    source = to_dot(caption).source
    assert f"budget_exhausted, WMQ {result.wmq} (unique)" in source and "not solved, WMQ 0" not in source
    assert json.loads(result.model_dump_json())["plan"] == []
