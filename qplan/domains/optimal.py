"""Optimal plan lengths for any folder of PDDL problems: Fast Downward's A* with LM-cut.

LM-cut is admissible, so A* with it returns a shortest plan (in unit-cost domains, the plan
with fewest actions). Each answer is kept in a sidecar file beside the problems,
``qplan-optimal.json``, under the digest of the problem and domain files: an edited problem is
solved again, a copied one is not. A problem that ran out of time is kept as such, with the
limit it had, and is tried again only under a longer limit.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from qplan.core.errors import InputFileError, PlannerFailure, QplanError

SIDECAR = "qplan-optimal.json"
FORMAT = 1
SEARCH = "astar(lmcut())"


@dataclass(frozen=True)
class Optimum:
    problem: Path
    length: int | None  # None: no plan found (timeout or unsolvable)
    status: str  # "optimal", "timeout", "unsolvable", "error"
    seconds: float
    time_limit_s: float
    cached: bool = False
    error: str | None = None


def content_key(problem: Path, domain: Path | None) -> str:
    """SHA-256 (16 hex digits) of the problem and domain files, read now: the run digest's
    formula (qplan.core.digest), without its per-path memory, since a file edited in place
    must not keep its old length."""
    h = hashlib.sha256(Path(problem).read_bytes())
    h.update(b"\0domain\0")
    if domain:
        h.update(Path(domain).read_bytes())
    return h.hexdigest()[:16]


def sidecar_of(problem: Path) -> Path:
    return problem.parent / SIDECAR


def read_sidecar(path: Path) -> dict:
    if not path.is_file():
        return {}
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise InputFileError(f"cannot read {path}: {exc}; move it away to compute the lengths again") from None
    entries = data.get("problems") if isinstance(data, dict) else None
    return entries if isinstance(entries, dict) else {}


def cached_length(problem: Path, domain: Path | None) -> int | None:
    """The optimal length a sidecar holds for this problem's exact content; None when unknown."""
    path = sidecar_of(problem)
    if not path.is_file():
        return None
    try:
        entry = read_sidecar(path).get(content_key(problem, domain))
    except (InputFileError, OSError):
        return None
    if isinstance(entry, dict) and entry.get("status") == "optimal" and isinstance(entry.get("length"), int):
        return entry["length"]
    return None


def _write_sidecar(path: Path, entries: dict) -> None:
    body = {"format": FORMAT, "search": SEARCH, "note": "optimal plan lengths by qplan optimal, keyed by the "
            "SHA-256 of the problem and domain files", "problems": {k: entries[k] for k in sorted(entries)}}
    fd, tmp = tempfile.mkstemp(prefix=".qplan-optimal-", dir=path.parent)
    with os.fdopen(fd, "w", encoding="utf-8") as handle:
        handle.write(json.dumps(body, indent=1) + "\n")
    os.replace(tmp, path)


def optimal_lengths(problems: list[tuple[Path, Path]], time_limit_s: float, on_done=None) -> list[Optimum]:
    """Solve each PDDL (problem, domain) optimally, or read the answer its sidecar keeps."""
    from qplan.core.fastdownward import TimeLimitReached, run_fd

    out = []
    for problem, dom in problems:
        key = content_key(problem, dom)
        side = sidecar_of(problem)
        entries = read_sidecar(side)
        entry = entries.get(key)
        if isinstance(entry, dict) and (entry.get("status") in ("optimal", "unsolvable")
                                        or float(entry.get("time_limit_s", 0)) >= time_limit_s):
            found = Optimum(problem, entry.get("length"), str(entry.get("status")), float(entry.get("seconds", 0)),
                            float(entry.get("time_limit_s", 0)), cached=True)
        else:
            started = time.perf_counter()
            error = None
            try:
                result = run_fd(dom, problem, "astar", "lmcut", timeout_s=time_limit_s)
                status = "optimal" if result.solved else "unsolvable"
                length = len(result.plan) if result.solved else None
                if result.solved and result.search_config != "astar(lmcut())":
                    # Fast Downward fell back to FF (LM-cut cannot read the task): not a proven optimum.
                    status, length, error = "error", None, f"LM-cut cannot read this task ({result.search_config} ran)"
            except TimeLimitReached:
                status, length = "timeout", None
            except (PlannerFailure, QplanError) as exc:
                status, length, error = "error", None, str(exc)
            seconds = round(time.perf_counter() - started, 3)
            found = Optimum(problem, length, status, seconds, time_limit_s, error=error)
            if status != "error":
                entries[key] = {"file": problem.name, "length": length, "status": status, "seconds": seconds,
                                "time_limit_s": time_limit_s}
                _write_sidecar(side, entries)
        out.append(found)
        if on_done:
            on_done(found)
    return out
