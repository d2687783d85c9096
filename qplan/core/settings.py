"""The settings of a run, declared once: what ``run.json``, every job and every trace carry.

``RunSettings`` are the settings every run of a bench shares (the budget, the accounting, the
decision limit...). ``RunConfig`` is one run's record of how it was made: the shared settings
plus the problem, planner, model and seed, and what the run ended with; it is a trace's
``config``, read back typed, so a tampered or damaged trace fails validation by name.

``RESUME_FIELDS`` lists the settings that must match for a resumed bench to reuse the runs it
finds: a run measured under another budget is another measurement. ``ROW_FIELDS`` are those of
them that every result row records, so a row can be judged without ``run.json``.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, StrictInt, field_validator

from qplan.core.defaults import DEFAULT_BUDGET, DEFAULT_MAX_STEPS


class RunSettings(BaseModel):
    """What every run of a bench shares; see ``RESUME_FIELDS`` for what a resume must match."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True)

    budget: StrictInt | None = Field(default=DEFAULT_BUDGET, ge=0, description="world-model query budget")
    accounting: Literal["unique", "strict"] = Field(default="unique", description="WMQ accounting policy")
    max_steps: StrictInt = Field(default=DEFAULT_MAX_STEPS, ge=1, description="decision limit of an LLM planner")
    cache: Literal["on", "off", "only"] = Field(default="on", description="LLM cache mode")
    api_base: str | None = Field(default=None, description="base URL of an OpenAI-compatible server")
    planner_options: dict[str, Any] = Field(default_factory=dict, description="-o options, as given")
    action_order: str = Field(default="sorted", description="sorted | recorded | recorded:<transcripts.jsonl>")
    timeout_s: float | None = Field(default=None, gt=0, allow_inf_nan=False, description="seconds per model call")
    deadline_s: float | None = Field(default=None, gt=0, allow_inf_nan=False, description="seconds per run")
    world: str = Field(default="auto", description="PDDL world model: auto, pddlgym or sas")

    @field_validator("timeout_s", "deadline_s", mode="before")
    @classmethod
    def _no_bool(cls, value):
        if isinstance(value, bool):
            raise ValueError("a number of seconds, not a boolean")
        return value

    def shared(self) -> RunSettings:
        """Only the shared settings (a subclass's own fields left out)."""
        return RunSettings(**{name: getattr(self, name) for name in RunSettings.model_fields})


RESUME_FIELDS: tuple[str, ...] = ("budget", "accounting", "max_steps", "planner_options", "action_order", "world")
ROW_FIELDS: tuple[str, ...] = ("budget", "accounting", "max_steps", "planner_options")


class RunConfig(RunSettings):
    """How one run was made (enough for ``qplan replay --rerun``) and how it ended."""

    problem_path: str = Field(min_length=1)
    domain_path: str | None = None
    planner: str = Field(min_length=1)
    seed: StrictInt
    model: str | None = None
    cache_path: str | None = None  # the LLM cache the run answered from
    plan: list[str] | None = None
    status: str | None = None
    # Traces of older versions recorded no world when it was pddlgym's; they read as "auto".
    world: str = "auto"
