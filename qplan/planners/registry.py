"""The explicit name -> planner table. A planner's module is imported on first use of its
name; planner modules import nothing heavy (the LLM layer loads when a client is built)."""

from __future__ import annotations

import difflib
import functools
import importlib
from collections.abc import Mapping
from dataclasses import dataclass, field

from pydantic.fields import FieldInfo

from qplan.core.errors import UnknownPlannerError, UsageError
from qplan.planners.base import Planner, unknown_option


@dataclass(frozen=True)
class PlannerSpec:
    """A registered name: where its class lives and the options the name fixes.

    Capabilities (needs a model, problem kinds) and the options a user may set are declared by
    the planner class itself; ``preset`` holds what the name stands for (``classical:astar-ff``
    is the classical planner with search=astar, heuristic=ff).
    """

    name: str
    module: str
    cls: str
    family: str
    description: str
    preset: dict[str, object] = field(default_factory=dict)
    package: str = "qplan"  # the distribution that provides it (a plugin's own package)

    def planner_class(self) -> type[Planner]:
        if self.family == "runtime" and self.name in _CLASSES:  # defined in a script, maybe in __main__
            return _CLASSES[self.name]
        return getattr(importlib.import_module(self.module), self.cls)

    @property
    def needs_model(self) -> bool:
        return self.planner_class().needs_model

    def create(self, options: Mapping[str, object] | None = None) -> Planner:
        """The planner with the name's preset and a run's ``options`` (unknown keys, and keys the
        name fixes, are refused)."""
        options = dict(options or {})
        own = self.option_fields()
        unknown = sorted(k for k in options if k not in own and k != "profile")
        if unknown:
            raise unknown_option(self.name, unknown[0], own)
        return self.planner_class()(self.name, {**self.preset, **options})

    def paper_options(self) -> dict[str, tuple[object, object, str]]:
        """What ``profile=paper`` changes: option -> (default, paper value, help); empty without a profile."""
        cls = self.planner_class()
        fields = cls.Options.model_fields
        return {k: (fields[k].get_default(), v, fields[k].description or "")
                for k, v in (cls.paper_profile or {}).items()}

    def option_fields(self) -> dict[str, FieldInfo]:
        """The options a user may set with ``-o`` (the preset's are fixed by the name)."""
        cls = self.planner_class()
        fixed = set(self.preset) | ({"profile"} if cls.paper_profile is None else set())
        return {k: v for k, v in cls.Options.model_fields.items() if k not in fixed}


_SEARCH_WORDS = {"astar": "A*", "wastar": "weighted A* (w=3)", "gbfs": "greedy best-first"}
_HEURISTIC_WORDS = {"lmcut": "LM-cut", "ff": "FF", "cg": "causal graph", "blind": "blind"}


def _classical(search: str, heuristic: str, name: str | None = None) -> PlannerSpec:
    return PlannerSpec(
        name=name or f"classical:{search}-{heuristic}",
        module="qplan.planners.classical",
        cls="ClassicalPlanner",
        family="classical",
        description=f"Fast Downward, {_SEARCH_WORDS[search]} with the {_HEURISTIC_WORDS[heuristic]} heuristic; "
        "WMQ = evaluated states - 1",
        preset={"search": search, "heuristic": heuristic},
    )


def _llm(name: str, module: str, cls: str, family: str, description: str, **preset: object) -> PlannerSpec:
    return PlannerSpec(name=name, module=f"qplan.planners.{module}", cls=cls, family=family,
                       description=description, preset=preset)


PLANNERS: dict[str, PlannerSpec] = {
    "bfs": PlannerSpec(name="bfs", module="qplan.planners.bfs", cls="BreadthFirst", family="search", description="breadth-first search through the oracle: every transition "
                       "it tries is a WMQ; works on any world model, cooking included"),
    "boomerang": _llm("boomerang", "boomerang", "Boomerang", "generative",
                      "the model proposes whole plans from the start; failures come back as feedback"),
    "toi-bfs": _llm("toi-bfs", "toi", "ToIBFS", "heuristic",
                    "Tree of Interaction, beam search: the model proposes k actions and rates states"),
    "toi-dfs": _llm("toi-dfs", "toi", "ToIDFS", "heuristic",
                    "Tree of Interaction, depth-first: children rated below the threshold are pruned"),
    "react": _llm("react", "react", "ReAct", "interactive", "one action at a time from the current state"),
    "react-select": _llm("react-select", "react", "ReActSelect", "interactive",
                         "one action at a time from any visited state the model chooses"),
    "reflexion": _llm("reflexion", "react", "Reflexion", "interactive",
                      "ReAct that reflects and restarts from the start when it cycles"),
    "io": _llm("io", "direct", "InputOutput", "non-interactive", "one call writes the whole plan", variant="io"),
    "io-p": _llm("io-p", "direct", "InputOutput", "non-interactive",
                 "I/O with action descriptions reworded for block-on-block moves", variant="io-p"),
    "io-cot": _llm("io-cot", "direct", "InputOutput", "non-interactive",
                   "I/O with step-by-step state tracking", variant="io-cot"),
    "io-cot-p": _llm("io-cot-p", "direct", "InputOutput", "non-interactive",
                     "I/O+CoT with reworded actions and the goal repeated after every step", variant="io-cot-p"),
    "planbench": _llm("planbench", "planbench.planner", "PlanBenchIO", "non-interactive",
                      "PlanBench's prompt (one-shot/zero-shot, English/PDDL), its plan extraction, one call"),
    "backprompt": _llm("backprompt", "planbench.planner", "BackPrompt", "generative",
                       "PlanBench's LLM-Modulo back-prompting: VAL-style feedback on the first failure, 15 rounds"),
    "autotos": _llm("autotos", "autotos", "AutoToSPlanner", "code",
                    "the model writes a successor function and a goal test in Python; unit tests against the "
                    "world feed failures back; then search over its code (sandboxed)"),
    "tos": _llm("tos", "autotos", "ThoughtOfSearch", "code",
                "Thought of Search: one reply per function, no tests, then search over the model's code"),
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
    if key in PLANNERS:
        return PLANNERS[key]
    if key in _RUNTIME:
        return _RUNTIME[key]
    found = plugin_specs()
    if key in found:
        return found[key]
    close = difflib.get_close_matches(key, [*PLANNERS, *found], n=1)
    hint = f" (did you mean {close[0]}?)" if close else ""
    broken = [b for b in plugin_problems() if b.plugin.name.lower() == key]
    if broken:
        raise UnknownPlannerError(broken[0].line())
    raise UnknownPlannerError(f"unknown planner {name!r}{hint}; run 'qplan planners' for the list")


def all_specs() -> dict[str, PlannerSpec]:
    """Built-in planners, then those of installed plugins (``qplan.planners`` entry points)."""
    return {**PLANNERS, **plugin_specs(), **_RUNTIME}


# Planner classes handed to the Python API in this process (qplan.solve(planner=MyPlanner)).
_RUNTIME: dict[str, PlannerSpec] = {}


def register(cls: type[Planner], name: str | None = None) -> PlannerSpec:
    """Make a planner class usable by name in this process (threads, not worker processes)."""
    reason = _not_a_planner(cls)
    if reason:
        raise UsageError(reason)
    key = (name or getattr(cls, "name", None) or cls.__name__).strip().lower()
    if key in PLANNERS:
        raise UsageError(f"the name {key!r} is a built-in planner's; pass another name")
    doc = (cls.__doc__ or "").strip().splitlines()
    _RUNTIME[key] = PlannerSpec(name=key, module=cls.__module__, cls=cls.__qualname__, family="runtime",
                                description=doc[0] if doc else "", package="(this program)")
    _CLASSES[key] = cls
    return _RUNTIME[key]


_CLASSES: dict[str, type[Planner]] = {}


def plugin_specs() -> dict[str, PlannerSpec]:
    return _plugins()[0]


def plugin_problems() -> list:
    """The planner plugins that could not be used (qplan.core.plugins.Broken), one line each."""
    return _plugins()[1]


@functools.lru_cache(maxsize=1)
def _plugins() -> tuple[dict[str, PlannerSpec], list]:
    from qplan.core.plugins import PLANNERS as GROUP
    from qplan.core.plugins import Broken, load_all

    loaded, broken = load_all(GROUP)
    specs: dict[str, PlannerSpec] = {}
    for plugin, cls in loaded:
        name = plugin.name.strip().lower()
        reason = _not_a_planner(cls)
        if reason is None and name in PLANNERS:
            reason = f"the name {name!r} is a built-in planner's"
        if reason is None and name in specs:
            reason = f"the name {name!r} is taken by {specs[name].package}"
        if reason:
            broken.append(Broken(plugin, reason))
            continue
        module, _, attr = plugin.target.partition(":")
        doc = (cls.__doc__ or "").strip().splitlines()
        specs[name] = PlannerSpec(name=name, module=module.strip(), cls=attr.strip(),
                                  family=str(getattr(cls, "family", "plugin")),
                                  description=str(getattr(cls, "description", "") or (doc[0] if doc else "")),
                                  package=plugin.package)
    return specs, broken


def _not_a_planner(cls: object) -> str | None:
    """Why a plugin's object cannot be registered as a planner; None when it can."""
    from qplan.planners.base import PlannerOptions

    if not (isinstance(cls, type) and issubclass(cls, Planner)):
        return f"{cls!r} is not a subclass of qplan.planners.base.Planner"
    if not (isinstance(cls.Options, type) and issubclass(cls.Options, PlannerOptions)):
        return f"{cls.__name__}.Options is not a subclass of qplan.planners.base.PlannerOptions"
    if not isinstance(cls.problem_kinds, frozenset) or not cls.problem_kinds:
        return f"{cls.__name__}.problem_kinds is not a non-empty frozenset"
    if getattr(cls, "__abstractmethods__", None):
        return f"{cls.__name__} does not implement {', '.join(sorted(cls.__abstractmethods__))}"
    return None


def forget_plugins() -> None:
    """Look for planner plugins again (after a package was installed or removed)."""
    from qplan.core.plugins import forget

    forget()
    _plugins.cache_clear()


def create(name: str, options: Mapping[str, object] | None = None) -> Planner:
    """Build the named planner with a run's ``options``."""
    return spec(name).create(options)
