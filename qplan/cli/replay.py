"""qplan replay: show a saved trace step by step, or run it again and compare."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated

import typer

from qplan.cli.errors import clean_exit, fail


@clean_exit
def replay(
    trace_file: Annotated[Path, typer.Argument(help="A trace written by --trace or by qplan bench (traces/).")],
    step: Annotated[bool, typer.Option("--step", help="Wait for a key after each event (q quits).")] = False,
    full: Annotated[bool, typer.Option("--full", help="Show every message of each LLM call, not only the last.")] = False,
    rerun: Annotated[bool, typer.Option("--rerun", help="Run it again with --cache only and check it reproduces exactly.")] = False,
    cache: Annotated[Path | None, typer.Option("--cache", help="With --rerun: the LLM cache file (llm.sqlite3) to "
                                               "answer from (default: the one the run recorded).")] = None,
    home: Annotated[Path | None, typer.Option("--home", help="With --rerun: a QPLAN_HOME folder whose cache to use "
                                              "(e.g. demo-out/home).")] = None,
    json_out: Annotated[bool, typer.Option("--json", help="Print the events as JSON lines (with --rerun: one JSON "
                                           "object with the check).")] = False,
) -> None:
    """Re-render a run: queries, answers, LLM prompts and replies, feedback."""
    from qplan.bench.replay import load_trace
    from qplan.bench.replay import rerun as rerun_trace

    trace = load_trace(trace_file)
    if rerun:
        check = rerun_trace(trace, cache=cache, home=home)
        if json_out:
            print(json.dumps({"reproduced": check.reproduced, "differences": check.differences,
                              "result": check.result.model_dump()}))
        if not check.reproduced:
            raise fail("rerun does not reproduce the trace: " + "; ".join(check.differences), 1)
        if not json_out:
            r = check.result
            print(f"reproduced: {r.status}, wmq {r.wmq}, {r.llm_calls} LLM calls, plan of {r.plan_length} steps")
        return
    if json_out:
        for event in trace.events:
            print(event.model_dump_json())
        return
    from qplan.cli.trace_view import TraceView

    TraceView(trace, full=full).show(pause=_pause if step else None)


def _pause() -> bool:
    """Wait for a key; False when the user asks to quit."""
    if not sys.stdin.isatty():
        return sys.stdin.readline() != ""
    return typer.getchar() not in ("q", "Q", "\x03")
