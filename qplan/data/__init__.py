"""Data shipped inside the package: domain files, seeded problem sets and cooking tasks.

Found through the installed package, so they work from a wheel as from a checkout (where a
``domains`` link at the top of the repository points here).
"""

from importlib.resources import files
from pathlib import Path


def shipped_domains() -> Path:
    """The folder that holds ``<domain>/domain.pddl`` and ``<domain>/problems/`` for every shipped set."""
    return Path(str(files(__name__) / "domains"))
