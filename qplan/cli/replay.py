"""qplan replay: show a saved trace step by step, or run it again and compare."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated

import typer

from qplan.cli import options as opt
from qplan.cli.errors import clean_exit, fail


@clean_exit
def replay(
    trace_file: Annotated[Path, typer.Argument(
        help="A trace written by --trace or by qplan bench (traces/), a recorded runs' transcripts file (.jsonl), "
        "or a PlanBench results file (.json).")],
    step: Annotated[bool, typer.Option("--step", help="Wait for a key after each event (q quits).")] = False,
    full: Annotated[bool, typer.Option("--full", help="Show every message of each LLM call, not only the last.")] = False,
    rerun: Annotated[bool, typer.Option("--rerun", help="Run it again with --cache only and check it reproduces exactly.")] = False,
    json_out: Annotated[bool, typer.Option("--json", help="Print the events as JSON lines (with --rerun: one JSON "
                                           "object with the check).")] = False,
    graph: Annotated[Path | None, typer.Option("--graph", help="Draw the explored state graph into FILE.svg, .png or .dot.")] = None,
    graph_limit: Annotated[int, typer.Option("--graph-limit", min=1, help="Most states drawn; bigger graphs keep the plan path and its neighbourhood.")] = 40,
    planner: Annotated[str | None, typer.Option(
        "--planner", "-p", help="Transcripts: the planner to replay them with (default: from the file name).")] = None,
    option: opt.PlannerOption = None,
    render: opt.Render = None,
    action_order: Annotated[str, typer.Option(
        "--action-order", help="Transcripts: recorded (default) or sorted order of offered actions.")] = "recorded",
    problems: Annotated[Path | None, typer.Option(
        "--problems", help="Transcripts: folder the problem paths are relative to "
        "(default: ../planbench/blocksworld beside the transcripts' folder; PlanBench results: "
        "../planbench/<domain>/generated_basic beside the runs folder).")] = None,
    cache: Annotated[Path | None, typer.Option("--cache", help="With --rerun: the LLM cache file (llm.sqlite3) to "
                                               "answer from (default: the one the run recorded).")] = None,
    home: Annotated[Path | None, typer.Option("--home", help="With --rerun: a QPLAN_HOME folder whose cache to use "
                                              "(e.g. demo-out/home).")] = None,
    time_scale: Annotated[float | None, typer.Option(
        "--time-scale", help="AutoToS logs: multiply AutoToS's wall-clock limits by this factor, for a machine "
        "that many times slower than the one the log was recorded on (default 1).")] = None,
) -> None:
    """Re-render a run: queries, answers, LLM prompts and replies, feedback.

    Given a transcripts file of recorded runs (../shared/paper_runs/*_transcripts.jsonl), replay
    every problem through the planner with the recorded replies and compare with the recorded
    outcomes (goal, WMQ, nodes, plan); exit 1 when one differs. Given a PlanBench results file
    (../shared/planbench_runs/), replay every problem with the recorded replies and compare the
    prompt, extracted plan, verdict and, for back-prompting, every feedback message and the rounds.
    """
    if trace_file.is_dir():
        raise fail(f"{trace_file} is a folder; replay takes one file: a trace (.json), a transcripts file (.jsonl), "
                   "a PlanBench results file (.json) or an AutoToS log (.txt)", 2)
    if trace_file.suffix == ".json" and _is_planbench(trace_file):
        from qplan.cli.replay_planbench import replay_planbench

        replay_planbench(trace_file, problems, json_out)
        return
    if trace_file.suffix == ".txt":
        from qplan.bench.replay.autotos import looks_like_autotos_log

        if looks_like_autotos_log(trace_file):
            from qplan.cli.replay_autotos import replay_autotos

            replay_autotos(trace_file, problems, json_out, 1.0 if time_scale is None else time_scale)
            return
    if time_scale is not None:
        raise fail(f"--time-scale applies to AutoToS logs only, and {trace_file} is not one", 2)
    if trace_file.suffix == ".jsonl" and _is_transcripts(trace_file):
        from qplan.cli.replay_runs import replay_recorded

        replay_recorded(trace_file, planner, opt.planner_options(option, None, render), action_order, problems,
                        json_out)
        return
    from qplan.bench.replay.traces import rerun as rerun_trace
    from qplan.bench.tracefile import load_trace

    if graph is not None:
        from qplan.bench.report.graph import check_format

        check_format(graph)  # a wrong suffix fails before the trace is read
    trace = load_trace(trace_file)
    if graph is not None:
        from qplan.bench.report.graph import draw_trace

        written = draw_trace(trace, graph, graph_limit)
        message = written.message(graph)
        typer.echo(f"qplan: {message}" if message else f"wrote {written.path}", err=True)
        return
    if rerun:
        check = rerun_trace(trace, trace_file, cache=cache, home=home)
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
    """Wait for a key (a line when stdin is not a terminal); False when the user asks to quit
    or the input has ended."""
    stdin = sys.stdin
    try:
        if stdin is None or not stdin.isatty():
            if stdin is None:
                return False
            line = stdin.readline()
            return line != "" and line.strip() not in ("q", "Q")
        print("-- any key: next event, q: quit --", file=sys.stderr, flush=True)
        return typer.getchar() not in ("q", "Q", "\x03")
    except (EOFError, OSError, ValueError):  # input closed or gone: stop like q
        return False


def _is_planbench(path: Path) -> bool:
    from qplan.bench.replay.planbench import is_planbench_results

    return is_planbench_results(path)


def _is_transcripts(path: Path) -> bool:
    """Whether a .jsonl file holds recorded runs (rows with ``responses``), not bench results."""
    try:
        with path.open(encoding="utf-8", errors="replace") as handle:
            first = next((line for line in handle if line.strip()), "")
        return "responses" in json.loads(first)
    except (OSError, ValueError, TypeError):
        return False
