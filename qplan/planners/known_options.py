"""Which ``-o KEY=VALUE`` options each planner reads, so a misspelt key is an error.

One function, ``check_options``, is the whole interface: it can be replaced by a check
against each planner's options model without touching its callers.
"""

from __future__ import annotations

from qplan.core.errors import UsageError
from qplan.planners import registry

_LLM = ("temperature", "render", "max_tokens", "format_retries")
_EXTRA = {"boomerang": ("parse",), "toi-bfs": ("k", "beam"), "toi-dfs": ("k", "threshold")}


def option_names(planner: str) -> tuple[str, ...]:
    spec = registry.spec(planner)
    if spec.family == "classical":
        return ("time_limit",)
    if not spec.needs_model:
        return ()
    return _LLM + _EXTRA.get(spec.name, ())


def check_options(planners: list[str], options: dict[str, object]) -> None:
    """Every key must be read by at least one of ``planners``; otherwise a usage error naming the valid keys."""
    valid: list[str] = []
    for name in planners:
        valid += [k for k in option_names(name) if k not in valid]
    unknown = [k for k in options if k not in valid]
    if not unknown:
        return
    which = ", ".join(registry.spec(p).name for p in planners)
    allowed = ", ".join(sorted(valid)) if valid else "none (it takes no options)"
    raise UsageError(f"unknown planner option {', '.join(map(repr, unknown))} for {which}; valid: {allowed}")
