"""A run's problem named by what it contains, not by how its path was spelled.

``p.pddl``, ``./p.pddl`` and ``/abs/p.pddl`` are one problem; so are two copies of one file.
The digest covers the domain file too, since the same problem text means another task under
another domain.
"""

from __future__ import annotations

import hashlib
from functools import lru_cache
from pathlib import Path


def problem_digest(problem_path: str | Path, domain_path: str | Path | None = None) -> str:
    """SHA-256 (hex, 16 digits) over the problem file and its domain file.

    A served world (``http://HOST:PORT``) has no file here: it is named by its address."""
    from qplan.core.urls import served_url

    url = served_url(problem_path)
    if url is not None:
        return hashlib.sha256(b"served\0" + url.encode()).hexdigest()[:16]
    domain = str(Path(domain_path).resolve()) if domain_path else None
    return _digest(str(Path(problem_path).resolve()), domain)


@lru_cache(maxsize=4096)
def _digest(problem: str, domain: str | None) -> str:
    h = hashlib.sha256()
    h.update(Path(problem).read_bytes())
    h.update(b"\0domain\0")
    if domain:
        h.update(Path(domain).read_bytes())
    return h.hexdigest()[:16]
