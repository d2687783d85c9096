"""Problems named by the address of a world server (``http://HOST:PORT``) instead of a file."""

from __future__ import annotations

import re
from pathlib import PurePath

# pathlib turns "http://h:1" into "http:/h:1"; a URL that went through a Path is read back too.
_URL = re.compile(r"^(https?):/{1,2}(?=[^/])(.*)$", re.I)


def served_url(value: object) -> str | None:
    """``value`` as a world server's URL (no trailing slash), or None when it names no server."""
    if not isinstance(value, str | PurePath):
        return None
    found = _URL.match(str(value).strip())
    if not found:
        return None
    return f"{found.group(1).lower()}://{found.group(2).rstrip('/')}"


class ServedProblem(str):
    """A server's URL standing where a problem path goes: it answers ``suffix``, ``name`` and
    ``stem`` as a path would, but keeps its two slashes (a Path would fold them)."""

    suffix = ""

    @property
    def name(self) -> str:
        return self.split("://", 1)[-1]

    stem = name
