"""The files a trace names, checked before a rerun opens them.

A trace names the files it was run on, so a tampered one could point ``replay --rerun`` at any
file; the file must look like a problem (or domain) before it is parsed, and a failure never
shows the file's contents.
"""

from __future__ import annotations

import re
from pathlib import Path

from qplan.core.errors import InputFileError, QplanError

_COMMENT = re.compile(r";[^\n]*")


def _bad(path: Path | str, what: str) -> InputFileError:
    return InputFileError(f"trace {path}: {what}")


def _head(path: Path) -> str:
    with path.open("rb") as handle:
        data = handle.read(65536)
    return _COMMENT.sub("", data.decode("utf-8", errors="replace")).lower()


def check_problem_file(path: str, domain: str | None, source: Path | str) -> None:
    """The trace's files must be a problem (PDDL or cooking task) and a domain, judged before parsing."""
    from qplan.domains.cooking.tasks import is_cooking_file

    p = Path(path)
    if not p.is_file():
        raise _bad(source, f"its problem file {path} does not exist")
    if p.suffix == ".json":
        if not is_cooking_file(p):
            raise _bad(source, f"its problem file {path} is not a cooking task; refusing to rerun")
    else:
        head = _head(p)
        if "(define" not in head or "(problem" not in head:
            raise _bad(source, f"its problem file {path} is not a PDDL problem; refusing to rerun")
    if domain is not None:
        d = Path(domain)
        if not d.is_file():
            raise _bad(source, f"its domain file {domain} does not exist")
        head = _head(d)
        if "(define" not in head or "(domain" not in head:
            raise _bad(source, f"its domain file {domain} is not a PDDL domain; refusing to rerun")


def load_checked(path: str, domain: str | None, source: Path | str, world: str = "auto"):
    """Load the trace's problem; a file that does not load is named, its contents never shown."""
    from qplan.domains.load import load_problem

    check_problem_file(path, domain, source)
    try:
        return load_problem(path, domain, world)
    except QplanError:
        raise _bad(source, f"its problem file {path} does not load as a problem") from None
