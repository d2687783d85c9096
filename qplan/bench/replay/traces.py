"""Running a saved trace again from the cache, and checking that it reproduces."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from qplan.core.errors import InputFileError, UsageError
from qplan.core.records import LLMCallEvent, QueryEvent, RunResult, Trace


def cache_for(trace: Trace, cache: str | Path | None = None, home: str | Path | None = None) -> Path:
    """The LLM cache a rerun reads: --cache FILE, else --home DIR's, else the one the run
    recorded, else the current QPLAN_HOME's."""
    from qplan.llm.paths import store_path

    if cache is not None:
        path = Path(cache)
        if not path.is_file():
            raise InputFileError(f"LLM cache not found: {path}")
        return path
    if home is not None:
        path = Path(home) / "llm.sqlite3"
        if not path.is_file():
            raise InputFileError(f"no LLM cache in {home} (expected {path})")
        return path
    recorded = trace.config.cache_path if trace.config else None
    if recorded and Path(recorded).is_file():
        return Path(recorded)
    return store_path()


def query_signature(trace: Trace) -> list[tuple]:
    """Queries as (state facts, action, next state facts or error, cached, charged, WMQ after)."""
    out = []
    for event in trace.queries():
        q, r = event.query, event.response
        outcome = tuple(trace.states[r.next_state_id]) if r.next_state_id is not None else ("error", r.error)
        out.append((tuple(trace.states[q.state_id]), q.action, outcome, r.cached, r.charged, event.wmq_after))
    return out


def llm_signature(trace: Trace) -> list[tuple]:
    """Model calls as (purpose, step, attempt, reply, prompt tokens, completion tokens)."""
    return [(c.purpose, c.step, c.attempt, c.text, c.prompt_tokens, c.completion_tokens)
            for c in trace.events if isinstance(c, LLMCallEvent)]


def event_counts(trace: Trace) -> dict[str, int]:
    counts: dict[str, int] = {}
    for event in trace.events:
        counts[event.kind] = counts.get(event.kind, 0) + 1
    return counts


def summary(trace: Trace) -> dict:
    calls = [e for e in trace.events if isinstance(e, LLMCallEvent)]
    queries = [e for e in trace.events if isinstance(e, QueryEvent)]
    return {
        "llm_calls": len(calls),
        "prompt_tokens": sum(c.prompt_tokens for c in calls),
        "completion_tokens": sum(c.completion_tokens for c in calls),
        "wmq": queries[-1].wmq_after if queries else 0,
        "queries": len(queries),
        "replies": [c.text for c in calls],
    }


@dataclass
class RerunCheck:
    result: RunResult
    differences: list[str]

    @property
    def reproduced(self) -> bool:
        return not self.differences


def rerun(trace: Trace, source: Path | str = "", cache: str | Path | None = None,
          home: str | Path | None = None) -> RerunCheck:
    """Execute the trace's run again with ``--cache only`` and list every difference.

    The model replies come from the cache the run recorded (``cache_path``), or the one named
    by ``cache`` (a file) or ``home`` (a QPLAN_HOME folder)."""
    from qplan.bench.run import options_from_config, run_planner
    from qplan.llm.store import Store

    config = trace.config
    if config is None:
        raise UsageError("this trace does not record how it was run (written by an older qplan); cannot rerun")
    from qplan.bench.replay.checks import load_checked
    from qplan.bench.tracefile import check_trace

    check_trace(trace, source)
    problem = load_checked(config.problem_path, config.domain_path, source, config.world)
    options = options_from_config(config, cache="only")
    store_file = cache_for(trace, cache, home) if trace.model else None
    if store_file is not None:
        options.llm_store = Store(store_file)
    result, again = run_planner(problem, config.planner, options)
    differences = []
    old, new = query_signature(trace), query_signature(again)
    for index, (a, b) in enumerate(zip(old, new, strict=False)):
        if a != b:
            if a[:5] == b[:5]:
                differences.append(f"query {index + 1}: recorded WMQ {a[5]} after it, rerun {b[5]}")
            else:
                differences.append(f"query {index + 1} differs: recorded {a[1]} -> {_outcome(a)}, "
                                   f"rerun {b[1]} -> {_outcome(b)}")
            break
    if len(old) != len(new):
        differences.append(f"recorded {len(old)} queries, rerun made {len(new)}")
    before, after = summary(trace), summary(again)
    for name in ("wmq", "llm_calls", "prompt_tokens", "completion_tokens"):
        if before[name] != after[name]:
            differences.append(f"{name}: recorded {before[name]}, rerun {after[name]}")
    if before["replies"] != after["replies"]:
        differences.append("the model's replies differ from the recorded ones")
    elif llm_signature(trace) != llm_signature(again):
        differences.append("the model calls' purposes, steps or token counts differ from the recorded ones")
    if event_counts(trace) != event_counts(again):
        differences.append(f"events: recorded {event_counts(trace)}, rerun {event_counts(again)}")
    recorded_status = config.status
    if recorded_status is not None and recorded_status != result.status:
        differences.append(f"status: recorded {recorded_status}, rerun {result.status}")
    recorded_plan = _plan(trace)
    if recorded_plan is not None and recorded_plan != result.plan:
        differences.append(f"plan: recorded {recorded_plan}, rerun {result.plan}")
    if result.status == "error" and result.error:
        if "no cached reply" in result.error:
            recorded = config.cache_path or "(not recorded)"
            differences.append(f"the cache {store_file} has no reply for a call of this run (the run recorded "
                               f"its cache as {recorded}); pass the run's cache with --cache FILE or --home DIR")
        else:
            differences.append(f"the rerun ended with an error: {result.error}")
    return RerunCheck(result, differences)


def _outcome(sig: tuple) -> str:
    outcome = sig[2]
    return f"error ({outcome[1]})" if outcome and outcome[0] == "error" else "a state"


def _plan(trace: Trace) -> list[str] | None:
    return list(trace.config.plan) if trace.config and trace.config.plan is not None else None
