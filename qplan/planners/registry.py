"""The explicit name -> planner table. Modules are imported only when a planner is built,
so choosing one planner never loads another's dependencies."""

from __future__ import annotations

import difflib
import importlib
from dataclasses import dataclass, field

from qplan.core.errors import UnknownPlannerError
from qplan.planners.base import Planner


@dataclass(frozen=True)
class PlannerSpec:
    name: str
    module: str
    cls: str
    needs_model: bool
    family: str
    description: str
    options: dict[str, object] = field(default_factory=dict)
    pddl_only: bool = False
    # True for a planner that changes what it does with the budget left; its success at a
    # smaller budget cannot be read off a run at a larger one.
    budget_aware: bool = False


_SEARCH_WORDS = {"astar": "A*", "wastar": "weighted A* (w=3)", "gbfs": "greedy best-first"}
_HEURISTIC_WORDS = {"lmcut": "LM-cut", "ff": "FF", "cg": "causal graph", "blind": "blind"}


def _classical(search: str, heuristic: str, name: str | None = None) -> PlannerSpec:
    return PlannerSpec(
        name=name or f"classical:{search}-{heuristic}",
        module="qplan.planners.classical",
        cls="ClassicalPlanner",
        needs_model=False,
        family="classical",
        description=f"Fast Downward, {_SEARCH_WORDS[search]} with the {_HEURISTIC_WORDS[heuristic]} heuristic; "
        "WMQ = evaluated states - 1",
        options={"search": search, "heuristic": heuristic},
        pddl_only=True,
    )


def _llm(name: str, module: str, cls: str, family: str, description: str, **options: object) -> PlannerSpec:
    return PlannerSpec(name=name, module=f"qplan.planners.{module}", cls=cls, needs_model=True, family=family,
                       description=description, options=options)


PLANNERS: dict[str, PlannerSpec] = {
    "bfs": PlannerSpec(name="bfs", module="qplan.planners.search", cls="BreadthFirst", needs_model=False,
                       family="search", description="breadth-first search through the oracle: every transition "
                       "it tries is a WMQ; works on any world model, cooking included"),
    "boomerang": _llm("boomerang", "boomerang", "Boomerang", "generative",
                      "the model proposes whole plans from the start; failures come back as feedback"),
    "toi-bfs": _llm("toi-bfs", "toi", "ToIBFS", "heuristic",
                    "Tree of Interaction, beam search: the model proposes k actions and rates states", k=2, beam=2),
    "toi-dfs": _llm("toi-dfs", "toi", "ToIDFS", "heuristic",
                    "Tree of Interaction, depth-first: children rated below the threshold are pruned",
                    k=2, threshold="maybe"),
    "react": _llm("react", "react", "ReAct", "interactive", "one action at a time from the current state"),
    "react-select": _llm("react-select", "react", "ReActSelect", "interactive",
                         "one action at a time from any visited state the model chooses"),
    "reflexion": _llm("reflexion", "react", "Reflexion", "interactive",
                      "ReAct that reflects and restarts from the start when it cycles"),
    "io": _llm("io", "io", "InputOutput", "non-interactive", "one call writes the whole plan"),
    "io-p": _llm("io-p", "io", "InputOutput", "non-interactive",
                 "I/O with action descriptions reworded for block-on-block moves"),
    "io-cot": _llm("io-cot", "io", "InputOutput", "non-interactive",
                   "I/O with step-by-step state tracking"),
    "io-cot-p": _llm("io-cot-p", "io", "InputOutput", "non-interactive",
                     "I/O+CoT with reworded actions and the goal repeated after every step"),
    "classical": _classical("gbfs", "lmcut", name="classical"),
    "classical:astar-lmcut": _classical("astar", "lmcut"),
    "classical:astar-ff": _classical("astar", "ff"),
    "classical:astar-cg": _classical("astar", "cg"),
    "classical:astar-blind": _classical("astar", "blind"),
    "classical:wastar-lmcut": _classical("wastar", "lmcut"),
    "classical:wastar-ff": _classical("wastar", "ff"),
    "classical:wastar-cg": _classical("wastar", "cg"),
    "classical:gbfs-lmcut": _classical("gbfs", "lmcut"),
    "classical:gbfs-ff": _classical("gbfs", "ff"),
    "classical:gbfs-cg": _classical("gbfs", "cg"),
}


def spec(name: str) -> PlannerSpec:
    key = name.strip().lower()
    if key not in PLANNERS:
        close = difflib.get_close_matches(key, list(PLANNERS), n=1)
        hint = f" (did you mean {close[0]}?)" if close else ""
        raise UnknownPlannerError(f"unknown planner {name!r}{hint}; run 'qplan planners' for the list")
    return PLANNERS[key]


def create(name: str, options: dict[str, object] | None = None) -> Planner:
    """Build the planner; ``options`` override the registry's defaults for this run."""
    found = spec(name)
    module = importlib.import_module(found.module)
    return getattr(module, found.cls)(found.name, **{**found.options, **(options or {})})
