"""Where qplan keeps its data: ``$QPLAN_HOME``, else the user data directory."""

from __future__ import annotations

import os
from pathlib import Path


def qplan_home() -> Path:
    explicit = os.environ.get("QPLAN_HOME")
    if explicit:
        home = Path(explicit)
    else:
        base = os.environ.get("XDG_DATA_HOME") or str(Path.home() / ".local" / "share")
        home = Path(base) / "qplan"
    home.mkdir(parents=True, exist_ok=True)
    return home


def store_path() -> Path:
    return qplan_home() / "llm.sqlite3"
