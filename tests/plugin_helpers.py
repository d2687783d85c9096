"""Plugins for tests: the example package (examples/qplan-tiles) made visible to
importlib.metadata without installing it, and packages of one's own making."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from qplan.domains.plugins import forget_plugins as forget_worlds
from qplan.planners.registry import forget_plugins as forget_planners

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "qplan-tiles"
TILES = EXAMPLE / "problems"


def example_entry_points() -> str:
    """The example's entry points, read from its pyproject.toml (entry_points.txt format)."""
    import tomllib

    project = tomllib.loads((EXAMPLE / "pyproject.toml").read_text())["project"]
    lines = []
    for group, points in sorted(project["entry-points"].items()):
        lines.append(f"[{group}]")
        lines += [f"{name} = {target}" for name, target in sorted(points.items())]
    return "\n".join(lines) + "\n"


def example_planners() -> list[str]:
    import tomllib

    return sorted(tomllib.loads((EXAMPLE / "pyproject.toml").read_text())["project"]["entry-points"]["qplan.planners"])


def write_dist(folder: Path, name: str, entry_points: str, version: str = "0.1.0") -> Path:
    """A distribution's metadata in ``folder`` (what pip would leave in site-packages)."""
    info = folder / f"{name.replace('-', '_')}-{version}.dist-info"
    info.mkdir(parents=True, exist_ok=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: {version}\n")
    (info / "entry_points.txt").write_text(entry_points)
    return folder


@contextmanager
def on_path(*folders: Path) -> Iterator[None]:
    """``folders`` on sys.path (plugins in them found) for the block; forgotten after it."""
    added = [str(f) for f in folders]
    sys.path[:0] = added
    forget_worlds()
    forget_planners()
    try:
        yield
    finally:
        for f in added:
            sys.path.remove(f)
        for name in [m for m in sys.modules if m == "qplan_tiles" or m.startswith("qplan_tiles.")]:
            del sys.modules[name]
        forget_worlds()
        forget_planners()


@contextmanager
def example_installed(tmp_path: Path) -> Iterator[None]:
    with on_path(write_dist(tmp_path / "site", "qplan-tiles", example_entry_points()), EXAMPLE):
        yield
