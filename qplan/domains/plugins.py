"""World models from other packages: factories declared under the ``qplan.worlds`` entry point.

A factory is a callable ``factory(problem: str) -> WorldModel | None``. It receives what the
user named (a file path or a URI such as ``tiles:3x3/seed=1``) and returns None when the
problem is not one of its own, so several plugins can share a command line. Two optional
attributes: ``suffixes`` (file endings it reads, so ``qplan bench FOLDER`` finds its files)
and ``description`` (one line for ``qplan worlds``). The world it returns may carry
``optimal_length`` (an int, when the simulator knows the shortest plan's length).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from qplan.core.errors import QplanError, UsageError
from qplan.core.world import WorldModel

WORLD_METHODS = ("initial_state", "is_goal", "valid_actions", "step", "parse_action", "find_actions",
                 "action_names", "objects", "paper_action_form", "state_facts", "goal_facts", "unmet_goals",
                 "describe_state", "describe_goal", "describe_domain")
# What the oracle and the plan check use; the rest is read by planners that prompt a model.
CORE_METHODS = ("initial_state", "is_goal", "valid_actions", "step", "parse_action", "state_facts", "unmet_goals")


@dataclass(frozen=True)
class WorldPlugin:
    name: str
    package: str
    version: str
    factory: object
    suffixes: tuple[str, ...]
    description: str


@lru_cache(maxsize=1)
def world_plugins() -> tuple[list[WorldPlugin], list]:
    """The usable world plugins (sorted by name) and the broken ones (qplan.core.plugins.Broken)."""
    from qplan.core.plugins import WORLDS, Broken, load_all

    loaded, broken = load_all(WORLDS)
    usable = []
    for plugin, factory in loaded:
        if not callable(factory):
            broken.append(Broken(plugin, f"{factory!r} is not callable (a factory from a problem to a world model)"))
            continue
        suffixes = tuple(str(s).lower() for s in getattr(factory, "suffixes", ()) or ())
        doc = (getattr(factory, "__doc__", "") or "").strip().splitlines()
        usable.append(WorldPlugin(plugin.name, plugin.package, plugin.version, factory, suffixes,
                                  str(getattr(factory, "description", "") or (doc[0] if doc else ""))))
    return usable, broken


def claims(path: Path) -> bool:
    """Whether some world plugin reads files with this ending (for folder scans)."""
    suffix = path.suffix.lower()
    return bool(suffix) and any(suffix in p.suffixes for p in world_plugins()[0])


def open_plugin_world(problem: str) -> tuple[WorldPlugin, WorldModel] | None:
    """The first plugin (by name) that opens ``problem``; None when none does.

    An error raised inside a plugin names the plugin; one that returns something that is not a
    world model is refused before any planner sees it.
    """
    for plugin in world_plugins()[0]:
        try:
            world = plugin.factory(problem)
        except QplanError:
            raise
        except Exception as exc:
            text = " ".join(str(exc).split())[:300]
            raise UsageError(f"world plugin {plugin.name!r} ({plugin.package}) failed on {problem}: "
                             f"{type(exc).__name__}: {text}") from None
        if world is None:
            continue
        missing = [m for m in WORLD_METHODS if not callable(getattr(world, m, None))]
        if missing or not isinstance(getattr(world, "name", None), str):
            what = ", ".join(missing) if missing else "name"
            raise UsageError(f"world plugin {plugin.name!r} ({plugin.package}) returned {type(world).__name__}, "
                             f"which lacks {what} of the world-model protocol (qplan.core.world.WorldModel)")
        return plugin, world
    return None


def forget_plugins() -> None:
    """Look for world plugins again (after a package was installed or removed)."""
    from qplan.core.plugins import forget

    forget()
    world_plugins.cache_clear()
