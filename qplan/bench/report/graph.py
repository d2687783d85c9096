"""The explored graph of one run, read from its trace and laid out by Graphviz.

Nodes are the states the oracle gave an id (the start and every state a query touched);
edges are the queries. A first execution of a transition is a WMQ edge; asking the same
transition again (free under ``unique``) is drawn once more as a thin dotted edge that lists
every repeat; an action the world refused points at a small cross and is dashed. The returned
plan (``trace.config.plan``) is followed from the start and drawn thick. Fast Downward
searches outside the oracle, so its graph is the plan alone with a note of its counts.

Big graphs keep the plan path (or the path to where the run stopped) and the states nearest
to it; each drawn state that lost neighbours gets a "+N" stub, and the title says how much was
left out.
"""

from __future__ import annotations

import shutil
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path

from qplan.core.errors import MissingDependencyError, UsageError
from qplan.core.files import write_atomic
from qplan.core.records import NoteEvent, QueryEvent, StepEvent, Trace

FORMATS = (".svg", ".png", ".dot")
DEFAULT_LIMIT = 40
MAX_TOOLTIP_FACTS = 60
BOOMERANG = "boomerang"

# Colours chosen to stay apart for colour-blind readers: blue plan, vermillion refusals.
PLAN_COLOUR = "#0060b0"
REFUSED_COLOUR = "#d55e00"
REPEAT_COLOUR = "#888888"
GOAL_FILL = "#ffe08a"
START_FILL = "#cde8cd"
DEAD_FILL = "#dddddd"


@dataclass
class Edge:
    """One drawn edge: a transition and the numbers of the queries that asked it.

    ``kind`` is ``wmq`` (first execution), ``repeat`` (asked again, answered from memory) or
    ``refused`` (the world said no; ``target`` is None). ``queries`` are 1-based positions
    among the trace's queries; ``wmq`` the WMQ count after each charged one.
    """

    source: int
    target: int | None
    action: str
    kind: str
    queries: list[int] = field(default_factory=list)
    wmq: list[int] = field(default_factory=list)
    reason: str | None = None
    on_plan: bool = False

    @property
    def charged(self) -> int:
        return len(self.wmq)


@dataclass
class ExploredGraph:
    title: str
    states: list[list[str]]
    edges: list[Edge]
    plan: list[str]
    plan_states: list[int]  # the states the plan passes through, start first (as far as it could be followed)
    goal: int | None
    solved: bool
    wmq: int | None  # None: counted outside the oracle and not recorded in the trace
    accounting: str
    notes: list[str] = field(default_factory=list)
    counts_only: bool = False  # Fast Downward: no states recorded, only its counts
    status: str = ""  # the run's status as recorded (budget_exhausted, no_plan, ...)
    kept: set[int] | None = None  # after limit(): the states drawn (None: all)
    hidden: set[int] = field(default_factory=set)  # after limit(): indices of edges not drawn
    stubs: dict[int, int] = field(default_factory=dict)  # drawn state -> queries not drawn
    left_out: str | None = None

    @property
    def start(self) -> int:
        return 0

    def wmq_edges(self) -> list[Edge]:
        return [e for e in self.edges if e.kind == "wmq"]

    def refused(self) -> list[Edge]:
        return [e for e in self.edges if e.kind == "refused"]

    def repeats(self) -> list[Edge]:
        return [e for e in self.edges if e.kind == "repeat"]

    def dead_ends(self) -> set[int]:
        """States other than the goal where something was tried and nothing was executed: only refusals."""
        moved = {e.source for e in self.edges if e.kind != "refused"}
        tried = {e.source for e in self.edges if e.kind == "refused"}
        return {s for s in tried - moved if s != self.goal}

    def leaves(self) -> set[int]:
        """States other than the goal from which nothing was ever asked (never expanded)."""
        asked = {e.source for e in self.edges}
        return {s for s in range(len(self.states)) if s not in asked and s != self.goal} if not self.counts_only else set()


def explored_graph(trace: Trace, wmq: int | None = None) -> ExploredGraph:
    """Every state and query of ``trace`` as a graph (nothing left out yet: see ``limit``)."""
    edges: list[Edge] = []
    first: dict[tuple[int, str], Edge] = {}
    repeats: dict[tuple[int, str], Edge] = {}
    refusals: dict[tuple[int, str], Edge] = {}
    refused_since_step = False
    number = 0
    for event in trace.events:
        if isinstance(event, StepEvent):
            if not refused_since_step and event.failed_index is not None and trace.planner == BOOMERANG:
                _step_refusal(event, first, refusals, edges)
            refused_since_step = False
            continue
        if not isinstance(event, QueryEvent):
            continue
        number += 1
        q, r = event.query, event.response
        key = (q.state_id, q.action)
        if not r.ok:
            refused_since_step = True
            edge = refusals.get(key)
            if edge is None:
                edge = refusals[key] = Edge(q.state_id, None, q.action, "refused", reason=r.error)
                edges.append(edge)
        elif r.cached:
            edge = repeats.get(key)
            if edge is None:
                edge = repeats[key] = Edge(q.state_id, r.next_state_id, q.action, "repeat")
                edges.append(edge)
        else:
            edge = first[key] = Edge(q.state_id, r.next_state_id, q.action, "wmq")
            edges.append(edge)
        edge.queries.append(number)
        if r.charged:
            edge.wmq.append(event.wmq_after)

    plan = list(trace.config.plan or []) if trace.config else []
    status = (trace.config.status or "") if trace.config else ""
    solved = status == "solved"
    queries = trace.queries()
    recorded_wmq = wmq
    wmq = queries[-1].wmq_after if queries else 0
    notes: list[str] = []
    counts_only = False
    fd = [n for n in trace.events if isinstance(n, NoteEvent) and "evaluated" in n.data and not queries]
    if not queries and status == "budget_exhausted" and not fd:
        # A budget spent without one oracle query was counted outside it: Fast Downward, stopped
        # past the budget before it reported any counts. Its WMQ is the run result's (when known).
        counts_only = True
        wmq = recorded_wmq
        where = f"at WMQ {wmq}" if wmq is not None else "(its WMQ is in the run's result, not the trace)"
        notes.append(f"the search ran outside the oracle and was stopped past the budget {where};\n"
                     "none of its states were recorded")
    elif fd:
        counts_only = True
        data = fd[-1].data
        wmq = max(int(data.get("evaluated", 0)) - 1, 0)
        notes.append(f"Fast Downward searched outside the oracle and reports only counts: expanded "
                     f"{data.get('expanded')}, generated {data.get('generated')}, evaluated {data.get('evaluated')} "
                     f"states (WMQ {wmq});\nthe states of its plan were not recorded")
    plan_states = [0]
    for action in plan:
        edge = first.get((plan_states[-1], action))
        if edge is None:
            break
        edge.on_plan = True
        plan_states.append(edge.target)  # type: ignore[arg-type]
    if not counts_only and len(plan_states) <= len(plan) and plan:
        notes.append(f"the plan could be followed through the recorded queries for {len(plan_states) - 1} "
                     f"of its {len(plan)} steps")
    goal = plan_states[-1] if solved and len(plan_states) == len(plan) + 1 and not counts_only else None
    title = f"{trace.planner} on {trace.problem}" + (f"\nmodel {trace.model}" if trace.model else "")
    return ExploredGraph(title=title, states=trace.states, edges=edges, plan=plan, plan_states=plan_states,
                         goal=goal, solved=solved, wmq=wmq, accounting=trace.accounting, notes=notes,
                         counts_only=counts_only, status=status)


def _step_refusal(step: StepEvent, first: dict, refusals: dict, edges: list[Edge]) -> None:
    """Boomerang's paper reading refuses misspelled actions before asking the oracle: draw them too."""
    if step.failed_index is None or step.failed_index >= len(step.proposal):
        return
    state = 0
    for action in step.executed:
        edge = first.get((state, action))
        if edge is None:
            return
        state = edge.target
    action = step.proposal[step.failed_index]
    key = (state, action)
    edge = refusals.get(key)
    if edge is None:
        edge = refusals[key] = Edge(state, None, action, "refused", reason="not one of the valid actions (never asked)")
        edges.append(edge)


def limit(graph: ExploredGraph, max_states: int = DEFAULT_LIMIT) -> ExploredGraph:
    """Fold a big graph: keep at most ``max_states`` states, those of the plan path (or of the
    path to the run's last state) and the ones nearest to it, and among them only the edges that
    first reached a state, the plan and the refusals on the path. Every other query touching a
    kept state is counted on that state's "+N" mark. Sets ``kept``, ``hidden``, ``stubs`` and
    ``left_out``; returns ``graph``."""
    total = len(graph.states)
    if graph.counts_only or (total <= max_states and len(graph.edges) <= 2 * max_states):
        return graph
    core = graph.plan_states if len(graph.plan_states) > 1 else _path_to_last(graph)
    # Distances along the edges that first reached each state (and the plan), the edges a folded
    # graph draws: so every kept state hangs on the core by drawn edges.
    tree: set[int] = set()
    reached: set[int] = {0}
    for index, e in enumerate(graph.edges):
        if e.kind == "wmq" and (e.target not in reached or e.on_plan):
            tree.add(index)
            reached.add(e.target)  # type: ignore[arg-type]
    neighbours: dict[int, set[int]] = {}
    for index in tree:
        e = graph.edges[index]
        neighbours.setdefault(e.source, set()).add(e.target)  # type: ignore[arg-type]
        neighbours.setdefault(e.target, set()).add(e.source)  # type: ignore[arg-type]
    distance = {s: 0 for s in core}
    todo = deque(core)
    while todo:
        s = todo.popleft()
        for n in sorted(neighbours.get(s, ())):
            if n not in distance:
                distance[n] = distance[s] + 1
                todo.append(n)
    ranked = sorted(distance, key=lambda s: (distance[s], s))
    kept = set(core) | set(ranked[:max_states])
    far = max((distance[s] for s in kept), default=0)
    hidden: set[int] = set()
    stubs: dict[int, int] = {}
    on_core = set(core)
    for index, e in enumerate(graph.edges):
        inside = e.source in kept and (e.target is None or e.target in kept)
        if inside and (index in tree or (e.kind == "refused" and e.source in on_core)):
            continue
        hidden.add(index)
        mark = e.source if e.source in kept else e.target
        if mark is not None and mark in kept:
            stubs[mark] = stubs.get(mark, 0) + (len(e.queries) or 1)
    around = "the plan path" if len(graph.plan_states) > 1 else "the path to the run's last state"
    folded = sum(len(graph.edges[i].queries) or 1 for i in hidden)
    graph.kept, graph.hidden, graph.stubs = kept, hidden, stubs
    graph.left_out = (f"folded: {len(kept)} of {total} states drawn ({around} and the states within {far} steps "
                      f"of it), {total - len(kept)} left out; drawn edges: those that first reached a state, the plan, "
                      f"refusals on the path; {folded} other queries are counted on the +N marks or left out")
    return graph


def _path_to_last(graph: ExploredGraph) -> list[int]:
    parent: dict[int, int | None] = {0: None}
    last = 0
    for e in graph.edges:
        if e.kind == "wmq" and e.target is not None:
            parent.setdefault(e.target, e.source)
            last = e.target
    path = [last]
    while parent.get(path[-1]) is not None:
        path.append(parent[path[-1]])  # type: ignore[arg-type]
    return path[::-1]


# -- drawing ---------------------------------------------------------------------

def to_dot(graph: ExploredGraph):
    """A ``graphviz.Digraph`` of ``graph``; classes on nodes and edges name their kind."""
    try:
        import graphviz
    except ImportError:
        raise MissingDependencyError("drawing graphs needs the graphviz Python package: "
                                     "pip install 'qplan[graphs]' (make install does)") from None

    dot = graphviz.Digraph("explored", graph_attr={
        "rankdir": "LR", "fontname": "Helvetica", "fontsize": "12", "labelloc": "t", "labeljust": "l",
        "label": _escape(_caption(graph)), "nodesep": "0.25", "ranksep": "0.45"},
        node_attr={"fontname": "Helvetica", "fontsize": "10", "shape": "ellipse", "style": "filled",
                   "fillcolor": "white"},
        edge_attr={"fontname": "Helvetica", "fontsize": "9", "arrowsize": "0.6"})
    if graph.counts_only:
        _draw_plan_only(dot, graph)
        return dot
    kept = graph.kept if graph.kept is not None else set(range(len(graph.states)))
    on_plan = set(graph.plan_states) if len(graph.plan_states) > 1 else set()
    dead, leaves = graph.dead_ends(), graph.leaves()
    for sid in sorted(kept):
        _state_node(dot, graph, sid, sid in on_plan, sid in dead, sid in leaves)
    for index, e in enumerate(graph.edges):
        if index in graph.hidden or e.source not in kept or (e.target is not None and e.target not in kept):
            continue
        _edge(dot, graph, index, e)
    for sid, count in sorted(graph.stubs.items()):
        dot.node(f"more{sid}", f"+{count}", shape="plaintext", style="", fontcolor=REPEAT_COLOUR,
                 tooltip=f"{count} queries from or to this state not drawn", **{"class": "stub"})
        dot.edge(f"s{sid}", f"more{sid}", style="dotted", color=REPEAT_COLOUR, arrowhead="none",
                 **{"class": "stub"})
    return dot


def _state_node(dot, graph: ExploredGraph, sid: int, on_plan: bool, dead: bool, leaf: bool) -> None:
    roles, attrs = [], {}
    if sid == graph.start:
        roles.append("start")
        attrs.update(fillcolor=START_FILL, penwidth="2")
    if sid == graph.goal:
        roles.append("goal")
        attrs.update(fillcolor=GOAL_FILL, shape="doubleoctagon", penwidth="2")
    if dead:
        roles.append("dead end")
        attrs.update(fillcolor=DEAD_FILL, shape="box", style="filled,rounded")
    if leaf:
        roles.append("not expanded")
        attrs.update(style="filled,dashed")
    if on_plan:
        attrs.update(color=PLAN_COLOUR, penwidth="2.5")
    label = "\n".join([r for r in roles if r != "not expanded"][:1] + [f"s{sid}"])
    facts = graph.states[sid]
    shown = facts[:MAX_TOOLTIP_FACTS] + ([f"... {len(facts) - MAX_TOOLTIP_FACTS} more"] if len(facts) > MAX_TOOLTIP_FACTS else [])
    tooltip = f"state s{sid}" + (f" ({', '.join(roles)})" if roles else "") + ":\n" + "\n".join(shown)
    classes = " ".join(["state"] + [r.replace(" ", "-") for r in roles] + (["plan"] if on_plan else []))
    dot.node(f"s{sid}", _escape(label), tooltip=_escape(tooltip), id=f"s{sid}", **attrs, **{"class": classes})


def _edge(dot, graph: ExploredGraph, index: int, e: Edge) -> None:
    numbers = ", ".join(f"q{n}" for n in e.queries)
    if e.kind == "refused":
        cross = f"x{index}"
        dot.node(cross, "\u2715", shape="plaintext", style="", fontcolor=REFUSED_COLOUR, fontsize="12",
                 tooltip=_escape(f"{e.action} refused: {e.reason}"), **{"class": "refusal"})
        free = "charged" if e.charged else "free"
        where = f"{numbers} refused ({free})" if numbers else "refused before asking (free)"
        dot.edge(f"s{e.source}", cross, _escape(f"{e.action}\n{where}"), style="dashed",
                 color=REFUSED_COLOUR, fontcolor=REFUSED_COLOUR, tooltip=_escape(f"{e.action}: {e.reason}"),
                 id=f"e{index}", **{"class": "refused"})
        return
    change = _change(graph.states[e.source], graph.states[e.target])  # type: ignore[index]
    if e.kind == "repeat":
        free = f"charged {e.charged}" if e.charged else "free"
        dot.edge(f"s{e.source}", f"s{e.target}", _escape(f"repeat {numbers} ({free})"), style="dotted",
                 color=REPEAT_COLOUR, fontcolor=REPEAT_COLOUR, constraint="false",
                 tooltip=_escape(f"{e.action} asked again: {numbers}\n{change}"), id=f"e{index}",
                 **{"class": "repeat"})
        return
    attrs = {"color": PLAN_COLOUR, "penwidth": "2.5", "fontcolor": PLAN_COLOUR} if e.on_plan else {}
    dot.edge(f"s{e.source}", f"s{e.target}", _escape(f"{e.action}\n{numbers} \u00b7 WMQ {e.wmq[0] if e.wmq else '-'}"),
             tooltip=_escape(f"{e.action}\n{change}"), id=f"e{index}",
             **attrs, **{"class": "wmq plan" if e.on_plan else "wmq"})


def _draw_plan_only(dot, graph: ExploredGraph) -> None:
    dot.node("s0", "start\ns0", fillcolor=START_FILL, penwidth="2", color=PLAN_COLOUR, id="s0",
             tooltip=_escape("start state:\n" + "\n".join(graph.states[0] if graph.states else [])),
             **{"class": "state start plan"})
    for i, action in enumerate(graph.plan, start=1):
        last = i == len(graph.plan)
        dot.node(f"p{i}", "goal" if last and graph.solved else f"after step {i}", shape="box",
                 style="dashed,filled" if not last else "filled", fillcolor=GOAL_FILL if last and graph.solved else "white",
                 tooltip="state not recorded (Fast Downward searched outside the oracle)", **{"class": "unrecorded"})
        dot.edge("s0" if i == 1 else f"p{i - 1}", f"p{i}", _escape(action), color=PLAN_COLOUR, penwidth="2.5",
                 fontcolor=PLAN_COLOUR, **{"class": "plan"})


def _change(before: list[str], after: list[str]) -> str:
    b, a = set(before), set(after)
    return "\n".join([f"+ {f}" for f in sorted(a - b)] + [f"- {f}" for f in sorted(b - a)]) or "(no change)"


def _caption(graph: ExploredGraph) -> str:
    queries = sum(len(e.queries) for e in graph.edges)
    status = "solved" if graph.solved else (graph.status if graph.counts_only and graph.status else "not solved")
    before = sum(1 for e in graph.refused() if not e.queries)
    unasked = f"; {before} actions refused before asking" if before else ""
    lines = [graph.title,
             f"{status}, WMQ {'?' if graph.wmq is None else graph.wmq} ({graph.accounting}); "
             f"{len(graph.states)} states, {queries} queries "
             f"({sum(len(e.queries) for e in graph.repeats())} repeated, {sum(len(e.queries) for e in graph.refused())} "
             f"refused{unasked}); plan of {len(graph.plan)} steps"]
    if not graph.counts_only:
        kinds = {e.kind for e in graph.edges}
        legend = ["thick blue: the plan"] if len(graph.plan_states) > 1 else []
        legend += ["dotted grey: asked again" + (" (free)" if graph.accounting == "unique" else "")] if "repeat" in kinds else []
        legend += ["dashed red: refused" + (" (free)" if graph.accounting == "unique" else "")] if "refused" in kinds else []
        legend += ["grey box: dead end (only refusals)"] if graph.dead_ends() else []
        legend += ["dashed outline: never expanded"] if graph.leaves() else []
        if legend:
            lines.append("; ".join(legend))
    lines += graph.notes
    if graph.left_out:
        lines += graph.left_out.split("; ", 1)
    return "\n".join(lines)


def _escape(text: str) -> str:
    # Graphviz reads backslash sequences in labels and tooltips: double real backslashes, keep line breaks.
    return text.replace("\\", "\\\\").replace("\n", "\\n")


# -- writing -----------------------------------------------------------------------

@dataclass
class Written:
    path: Path  # the file written: the one asked for, or the .dot when Graphviz is missing
    dot_missing: bool = False

    def message(self, asked: Path) -> str | None:
        if not self.dot_missing:
            return None
        return (f"Graphviz 'dot' is not installed (apt-get install graphviz), so {asked} was not drawn; "
                f"wrote its layout source {self.path} instead")


def dot_available() -> bool:
    return shutil.which("dot") is not None


def check_format(path: Path) -> str:
    if path.suffix.lower() not in FORMATS:
        raise UsageError(f"graph file {path} must end in .svg, .png or .dot")
    return path.suffix.lower()[1:]


def write_graph(graph: ExploredGraph, path: str | Path) -> Written:
    """Write ``graph`` as SVG, PNG or DOT, chosen by the file name; without ``dot`` write DOT."""
    path = Path(path)
    fmt = check_format(path)
    dot = to_dot(graph)
    if fmt == "dot":
        write_atomic(path, dot.source)
        return Written(path)
    if not dot_available():
        source = path.with_suffix(".dot")
        write_atomic(source, dot.source)
        return Written(source, dot_missing=True)
    write_atomic(path, dot.pipe(format=fmt))
    return Written(path)


def draw_trace(trace: Trace, path: str | Path, max_states: int = DEFAULT_LIMIT, wmq: int | None = None) -> Written:
    """Draw ``trace``; ``wmq`` is the run result's count, for runs counted outside the oracle."""
    return write_graph(limit(explored_graph(trace, wmq), max_states), path)
