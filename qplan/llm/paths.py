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
    try:
        home.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        from qplan.core.errors import InputFileError

        raise InputFileError(f"cannot create qplan's data folder {home}: {exc.strerror}; "
                             "set QPLAN_HOME to a writable folder") from None
    return home


def store_path() -> Path:
    return qplan_home() / "llm.sqlite3"


def model_cache() -> Path:
    """Where model weights are assembled: ``$QPLAN_MODEL_CACHE``, else the user cache directory.

    Kept apart from ``QPLAN_HOME`` so that a fresh home (every test has one) does not write
    another copy of the weights.
    """
    explicit = os.environ.get("QPLAN_MODEL_CACHE")
    if explicit:
        path = Path(explicit)
    else:
        base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
        path = Path(base) / "qplan" / "models"
    path.mkdir(parents=True, exist_ok=True)
    return path
