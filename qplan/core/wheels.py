"""Finding files shipped inside installed wheels (binaries, drivers) without importing them."""

from __future__ import annotations

import importlib.util
from pathlib import Path

from qplan.core.errors import MissingDependencyError


def wheel_file(package: str, relative: str, distribution: str, what: str) -> Path:
    """``relative`` inside ``package``'s folder; a clear error naming ``distribution`` if absent."""
    # find_spec does not run the package's __init__ (up_fast_downward's pulls in unified-planning).
    spec = importlib.util.find_spec(package)
    if spec is None or not spec.submodule_search_locations:
        raise MissingDependencyError(f"{what} is not installed: pip install {distribution}")
    path = Path(list(spec.submodule_search_locations)[0]) / relative
    if not path.is_file():
        raise MissingDependencyError(f"the {distribution} wheel has no {what} at {path}")
    return path
