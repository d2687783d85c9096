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
MaxSteps = Annotated[int, typer.Option("--max-steps", min=1, help="Decision limit for LLM planners.")]
Model = Annotated[str | None, typer.Option("--model", "-m", help="Model for LLM planners (a litellm model string).")]
Cache = Annotated[str, typer.Option("--cache", help="LLM cache: on (read and write), off, or only (never call a model).")]
ApiBase = Annotated[str | None, typer.Option("--api-base", help="Base URL of an OpenAI-compatible server (vLLM, llama.cpp).")]
