"""Plugins: objects other packages declare under qplan's entry-point groups.

``qplan.worlds`` names factories of world models, ``qplan.planners`` names planner classes.
They are found with :mod:`importlib.metadata` only when a command needs them (``qplan --help``
reads no package metadata), and each is loaded on its own: a plugin that fails to import is
kept as a one-line problem beside the others, never an exception that stops them.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

WORLDS = "qplan.worlds"
PLANNERS = "qplan.planners"


@dataclass(frozen=True)
class Plugin:
    """One entry point: its name, the package (distribution) that declares it, and where it points."""

    group: str
    name: str
    package: str
    version: str
    target: str  # "module:attribute", as written in the package's metadata

    def load(self) -> object:
        from importlib.metadata import EntryPoint

        return EntryPoint(self.name, self.target, self.group).load()


@dataclass(frozen=True)
class Broken:
    """A plugin that could not be loaded, and why, in one line."""

    plugin: Plugin
    reason: str

    def line(self) -> str:
        return (f"plugin {self.plugin.name!r} of {self.plugin.package} ({self.plugin.group} -> "
                f"{self.plugin.target}) could not be loaded: {self.reason}")


@cache
def declared(group: str) -> tuple[Plugin, ...]:
    """Every entry point of ``group`` in the installed packages, sorted by name then package."""
    from importlib.metadata import distributions

    found: dict[tuple[str, str], Plugin] = {}
    for dist in distributions():
        package = dist.metadata["Name"] or "?"
        for ep in dist.entry_points:
            if ep.group == group:
                # The same distribution seen twice on the path (an editable install and a copy) is one.
                found.setdefault((ep.name, package), Plugin(group, ep.name, package, dist.version or "", ep.value))
    return tuple(found[k] for k in sorted(found))


def load_all(group: str) -> tuple[list[tuple[Plugin, object]], list[Broken]]:
    """The loaded objects of ``group`` and the plugins that failed, each failure in one line."""
    loaded, broken = [], []
    for plugin in declared(group):
        try:
            loaded.append((plugin, plugin.load()))
        except Exception as exc:  # any error inside someone else's package: report it, go on
            broken.append(Broken(plugin, _one_line(exc)))
    return loaded, broken


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or "(no message)"
    return f"{type(exc).__name__}: {text[:300]}"


def forget() -> None:
    """Read the installed packages again (after a test installs or removes one)."""
    declared.cache_clear()
