"""Choosing the PDDL world model: pddlgym (what the paper's code used) or the SAS+ grounding.

``auto`` keeps pddlgym wherever it reads the domain, so recorded runs replay with the
action strings and transitions they were made with, and falls back to Fast Downward's
translator for everything else (ADL, equality, action costs, ``either`` types, ...).
"""

from __future__ import annotations

from pathlib import Path

from qplan.core.errors import PDDLError, UsageError
from qplan.domains.bounds import LoadLimitError, LoadLimits
from qplan.domains.bounds import current as current_limits

WORLDS: tuple[str, ...] = ("auto", "pddlgym", "sas")


def open_pddl_world(domain: str | Path, problem: str | Path, world: str = "auto", limits: LoadLimits | None = None):
    """The world model of a PDDL problem with the chosen backend; its ``backend`` says which.
    Grounding obeys ``limits`` (default: the current ones, see qplan.domains.bounds)."""
    if world not in WORLDS:
        raise UsageError(f"unknown world model {world!r}; choose from {', '.join(WORLDS)}")
    clock = (limits or current_limits()).start()
    if world == "sas":
        from qplan.domains.sas.world import SASWorld

        return SASWorld.from_files(domain, problem, clock)
    from qplan.domains.pddl.world import PDDLWorld

    if world == "pddlgym":
        gym_world = PDDLWorld.from_files(domain, problem, clock)
        gym_world.check_pddlgym()
        return gym_world
    try:
        gym_world = PDDLWorld.from_files(domain, problem, clock)
        gym_world.check_pddlgym()
        return gym_world
    except LoadLimitError:
        raise  # the translator would meet the same limit, later
    except PDDLError as gym_error:
        from qplan.domains.sas.world import SASWorld

        try:
            return SASWorld.from_files(domain, problem, clock)
        except PDDLError as sas_error:
            # A file neither reads is reported in the translator's words unless only pddlgym's
            # reader says something (the translator may die without a message).
            raise (sas_error if str(sas_error) else gym_error) from None
