"""The problem record: what is known about one problem, with or without its world model."""

from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path

from qplan.core.world import WorldModel


@dataclass(frozen=True)
class ProblemInfo:
    """A problem as a planner sees it: identity, files and known optimum; no world model."""

    key: str  # "<folder>/<file>", the identity used in results and transcripts
    domain_name: str
    problem_path: Path
    domain_path: Path | None
    optimal_length: int | None
    kind: str = "pddl"  # "pddl" or "cooking"
    backend: str = "pddlgym"  # the world model: pddlgym, sas (Fast Downward's grounding) or cooking


@dataclass(frozen=True)
class LoadedProblem(ProblemInfo):
    """A problem ready to plan on. Only the runner holds the world; it hands planners an oracle."""

    world: WorldModel | None = None

    def info(self) -> ProblemInfo:
        return ProblemInfo(**{f.name: getattr(self, f.name) for f in fields(ProblemInfo)})
