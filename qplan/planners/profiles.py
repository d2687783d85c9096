"""Planner profiles: ``-o profile=paper`` runs a planner the way the paper's published code did.

The default profile is qplan's own reading of the paper's text. Every way the paper's code
behaves differently is a named planner option below; the ``paper`` profile sets them all,
and an option given explicitly still wins (``-o profile=paper -o rate_cache=true``). The
rules are those of ``../shared/specs/paper_toi_react.md``; docs/faithfulness.md measures
each option's effect on the paper's recorded runs.
"""

from __future__ import annotations

from dataclasses import dataclass

from qplan.core.errors import UsageError

PROFILES = ("default", "paper")
_TRUE = {"true", "1", "yes", "on"}
_FALSE = {"false", "0", "no", "off"}


@dataclass(frozen=True)
class ProfileOption:
    name: str
    default: str
    paper: str
    help: str


_TOI = [
    ProfileOption("parse", "tolerant", "paper",
                  "paper: read the first 'Actions:' line, split it on ', ' and remove spaces; every piece must "
                  "equal an offered action spelled the pddlgym way (stack(a:default,b:default)), else re-prompt; "
                  "the first 'Rating:' line must be exactly sure, maybe or impossible (any case)"),
    ProfileOption("exact_count", "false", "true",
                  "a proposal must name exactly k actions, else re-prompt (a repeated action counts twice and "
                  "is executed once)"),
    ProfileOption("offer", "all", "untried",
                  "the actions offered from a state: all valid ones, or those not yet taken from it; the skip "
                  "rule (k or fewer offered: take them all without a call) applies to what is offered"),
    ProfileOption("retry", "conversation", "fresh",
                  "how an unreadable answer is re-asked: a reminder appended to the conversation, or a fresh "
                  "single-turn prompt with an error line at the top"),
    ProfileOption("format_retries", "3", "4", "re-prompts per decision after the first call (paper: 5 calls in all)"),
    ProfileOption("carry_feedback", "false", "true",
                  "the error line of a decision that failed every attempt is carried into that module's next "
                  "prompt, even for another state"),
    ProfileOption("rate_cache", "true", "false",
                  "rate each state once (cached; a goal is 'sure' without a call) or every child with its own "
                  "call (repeats, duplicates and goal states included)"),
    ProfileOption("goal_check", "generated", "selected",
                  "generated: a child is checked as soon as it is generated and the search stops there; "
                  "selected: only the state the search selects is checked (DFS: the stack top after each "
                  "rating; BFS: the new beam), so a goal child may be missed"),
    ProfileOption("failed_rating", "maybe", "stop",
                  "a rating still unreadable after the re-prompts counts as maybe, or ends this iteration's "
                  "ratings (the children not rated are dropped; from the published code, never seen in the "
                  "recorded runs)"),
]
_DFS = _TOI + [
    ProfileOption("rate_order", "first", "last", "rate children first-to-last or last-to-first"),
    ProfileOption("push", "by_rating", "as_rated",
                  "push kept children worst first (the best is popped next) or in the order they were rated"),
    ProfileOption("revisit", "false", "true",
                  "children at states seen before are dropped, or rated and pushed again"),
]
_BFS = _TOI + [
    ProfileOption("beam_from", "all", "children",
                  "all: the best of old beam and new children, states not expanded yet first, refilled from "
                  "earlier states when stuck; children: the best `beam` new children only (rating, then the "
                  "earliest), impossible ones and repeats included"),
    ProfileOption("revisit", "false", "true", "children at states seen before are dropped, or kept as candidates"),
    ProfileOption("failed_proposal", "next", "stop",
                  "after a proposal fails every attempt, go on with the next beam state, or end the proposal "
                  "phase (later states go unproposed; with nothing proposed the beam is kept)"),
]
_REACT = [
    ProfileOption("parse", "tolerant", "paper",
                  "paper: the first 'Action:' line with spaces removed must equal a valid action spelled the "
                  "pddlgym way, else re-prompt (no WMQ); after every attempt failed the decision is spent"),
    ProfileOption("retry", "conversation", "fresh",
                  "a re-prompt repeats the observation with an error line at the top (the history is kept)"),
    ProfileOption("format_retries", "3", "4", "re-prompts per decision after the first call (paper: 5 calls in all)"),
    ProfileOption("carry_feedback", "false", "true",
                  "the error line of a decision that failed every attempt opens the next decision's prompt"),
    ProfileOption("plan", "path", "shortest",
                  "the plan returned: the actions taken, or the shortest start-to-goal path over the explored "
                  "transitions"),
]
_BOOMERANG = [
    ProfileOption("parse", "tolerant", "paper",
                  "paper: the first 'Action Sequence:' line split on ', ', each piece compared verbatim with "
                  "the pddlgym spelling; no format re-prompts"),
    ProfileOption("stop_at_goal", "true", "false",
                  "stop a rollout as soon as it reaches the goal, or play the whole sequence and check the goal "
                  "at its end (unset: false with parse=paper, as before)"),
]

OPTIONS: dict[str, list[ProfileOption]] = {
    "boomerang": _BOOMERANG, "toi-bfs": _BFS, "toi-dfs": _DFS, "react": _REACT,
}


def apply_profile(planner: str, options: dict[str, object]) -> dict[str, object]:
    """``options`` with the chosen profile's values filled in where not given explicitly."""
    options = dict(options)
    profile = str(options.pop("profile", "default") or "default").strip().lower()
    if profile not in PROFILES:
        raise UsageError(f"unknown profile {profile!r}; choose from {', '.join(PROFILES)}")
    if profile == "default":
        return options
    if planner not in OPTIONS:
        raise UsageError(f"planner {planner} has no {profile} profile; profiles exist for {', '.join(OPTIONS)}")
    filled = {o.name: o.paper for o in OPTIONS[planner]}
    filled.update(options)
    filled["profile"] = profile
    return filled


def flag(options: dict, name: str, default: bool) -> bool:
    value = options.get(name, default)
    if isinstance(value, bool):
        return value
    text = str(value).strip().lower()
    if text in _TRUE:
        return True
    if text in _FALSE:
        return False
    raise UsageError(f"planner option {name}={value!r} must be true or false")


def pick(options: dict, name: str, default: str, allowed: tuple[str, ...]) -> str:
    value = str(options.get(name, default)).strip().lower()
    if value not in allowed:
        raise UsageError(f"planner option {name} must be one of {', '.join(allowed)}, not {value!r}")
    return value
