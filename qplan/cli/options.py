"""Options shared by several commands, spelled the same everywhere."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

Budget = Annotated[int, typer.Option("--budget", "-b", min=0, help="World-model query budget (success needs WMQ <= budget).")]
Seed = Annotated[int, typer.Option("--seed", "-s", help="Seed for every random choice of the run.")]
Json = Annotated[bool, typer.Option("--json", help="Print one JSON object on stdout instead of text.")]
DomainFile = Annotated[
    Path | None,
    typer.Option("--domain", "-d", help="Domain file (default: domain.pddl next to the problem or in its parent)."),
]
Planner = Annotated[str, typer.Option("--planner", "-p", help="Planner name; see 'qplan planners'.")]
Accounting = Annotated[
    str, typer.Option("--accounting", help="WMQ accounting: 'unique' (repeats and invalid actions free) or 'strict'."),
]
MaxSteps = Annotated[int | None, typer.Option(
    "--max-steps", min=1, show_default=False,
    help="Decision limit for LLM planners (default 20; 5 for local/ models, which take seconds per call).")]
Model = Annotated[str | None, typer.Option("--model", "-m", help="Model for LLM planners (a litellm model string).")]
Cache = Annotated[str, typer.Option("--cache", help="LLM cache: on (read and write), off, or only (never call a model).")]
ApiBase = Annotated[str | None, typer.Option("--api-base", help="Base URL of an OpenAI-compatible server (vLLM, llama.cpp).")]
ApiKey = Annotated[str | None, typer.Option(
    "--api-key", envvar="QPLAN_API_KEY", show_default=False,
    help="API key for the model (default: the provider's variable, e.g. OPENAI_API_KEY; with --api-base and "
         "no key, a placeholder for keyless servers). Never written to traces, logs or results.")]
Temperature = Annotated[float | None, typer.Option("--temperature", "-t", help="Sampling temperature for LLM planners (default 0.7).")]
Render = Annotated[str | None, typer.Option("--render", help="State text: 'text' (deterministic, default) or 'llm' (the model writes it).")]
ActionOrder = Annotated[
    str, typer.Option("--action-order", help="Order of the actions a planner takes without asking the model: "
                      "sorted (default), or recorded (from the replay/ model's transcripts, to reproduce them)."),
]
Timeout = Annotated[
    float | None, typer.Option("--timeout", min=0.001, help="Seconds one model call may take (default 120); a slow call is retried."),
]
Deadline = Annotated[
    float | None, typer.Option("--deadline", min=0.001, help="Seconds one run may take in all; past it the run ends as an error."),
]
World = Annotated[
    str,
    typer.Option("--world", help="PDDL world model: auto (pddlgym where it reads the domain, else Fast "
                 "Downward's translator), pddlgym, or sas (the translator's grounding)."),
]
PlannerOption = Annotated[
    list[str] | None,
    typer.Option("--option", "-o", help="Planner option KEY=VALUE, repeatable (k=3, beam=2, threshold=sure, profile=paper); "
                     "see 'qplan planners --details'."),
]


def planner_options(pairs: list[str] | None, temperature: float | None = None, render: str | None = None) -> dict:
    """``["k=3", "parse=paper"]`` -> ``{"k": "3", "parse": "paper"}``; bad pairs are usage errors."""
    from qplan.core.errors import UsageError

    out: dict[str, object] = {}
    for pair in pairs or []:
        key, sep, value = pair.partition("=")
        if not sep or not key.strip():
            raise UsageError(f"planner option {pair!r} is not KEY=VALUE")
        out[key.strip()] = value.strip()
    if temperature is not None:
        out["temperature"] = temperature
    if render is not None:
        out["render"] = render
    return out


def max_steps_for(max_steps: int | None, model: str | None) -> int:
    """--max-steps, else the default for the model (qplan.llm.context)."""
    if max_steps is not None:
        return max_steps
    from qplan.llm.context import default_max_steps

    return default_max_steps(model)


def choice(value: str, allowed: tuple[str, ...], what: str) -> str:
    """``value`` if it is one of ``allowed``; otherwise a usage error naming the choices."""
    from qplan.core.errors import UsageError

    if value not in allowed:
        raise UsageError(f"unknown {what} {value!r}; choose from {', '.join(allowed)}")
    return value
