"""Canonical run keys: one key per planner x model x seed x problem, however it was named.

A problem is identified by the digest of its file and its domain file, so ``p.pddl``,
``./p.pddl`` and an absolute path are one problem, and a resumed bench recognises its runs
from any working directory. Rows written before results carried the digest fall back to
the digest of the file their path names, and to the path itself when that file is gone.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from functools import lru_cache
from pathlib import Path

from qplan.core.digest import problem_digest
from qplan.core.records import RunResult
from qplan.core.settings import ROW_FIELDS


def run_key(planner: str, model: str | None, seed: int, problem_id: str) -> str:
    return f"{planner}|{model or '-'}|{seed}|{problem_id}"


def problem_id(problem_path: str | Path, domain_path: str | Path | None) -> str:
    try:
        return problem_digest(problem_path, domain_path)
    except OSError:
        return str(problem_path)


@lru_cache(maxsize=4096)
def _legacy_id(problem_path: str) -> str:
    from qplan.core.errors import QplanError
    from qplan.domains.load import find_domain

    path = Path(problem_path)
    if not path.is_file():
        return problem_path
    domain = None
    if path.suffix == ".pddl":
        try:
            domain = find_domain(path)
        except QplanError:
            return problem_path
    return problem_id(path, domain)


def result_problem_id(result: RunResult) -> str:
    if result.problem_sha256:
        return result.problem_sha256
    return _legacy_id(result.problem_path or result.problem)


def result_key(result: RunResult) -> str:
    return run_key(result.planner, result.model, result.seed, result_problem_id(result))


def settings_of(result: RunResult) -> tuple:
    """What else must match for two rows to be the same measurement (qplan.core.settings)."""
    return tuple(json.dumps(getattr(result, name), sort_keys=True, default=str) for name in ROW_FIELDS)


def latest_per_run(results: Iterable[RunResult]) -> list[RunResult]:
    """One row per run: a later row of the same run and settings replaces an earlier one (a
    retried error, the same folder named twice)."""
    out: dict[tuple, RunResult] = {}
    for r in results:
        out[(result_key(r), *settings_of(r))] = r
    return list(out.values())
