"""qplan replay TRANSCRIPTS.jsonl: replay recorded runs and compare with what they recorded."""

from __future__ import annotations

import json
from pathlib import Path

from qplan.cli.errors import fail
from qplan.core.errors import InputFileError


def replay_recorded(transcripts: Path, planner: str | None, options: dict, action_order: str,
                    problems: Path | None, json_out: bool) -> None:
    from qplan.bench.replay.paper_runs import planner_of, replay_transcripts

    if not transcripts.is_file():
        raise InputFileError(f"transcripts file not found: {transcripts}")
    if action_order not in ("recorded", "sorted"):
        raise InputFileError(f"--action-order takes recorded or sorted, not {action_order!r}")
    planner = planner or planner_of(transcripts)
    base = problems or transcripts.resolve().parent.parent / "planbench" / "blocksworld"
    if not base.is_dir():
        raise InputFileError(f"problem folder not found: {base} (pass --problems)")
    replayed = replay_transcripts(transcripts, base, planner=planner, options=options, action_order=action_order)
    matches = sum(r.matches for r in replayed)
    exact = sum(r.exact for r in replayed)
    if json_out:
        print(json.dumps({"planner": planner, "options": options, "action_order": action_order,
                          "problems": len(replayed), "matches": matches, "exact": exact,
                          "runs": [{"problem": r.problem, "recorded_goal": r.recorded_goal, "goal": r.goal,
                                    "recorded_wmq": r.recorded_wmq, "wmq": r.wmq, "recorded_nodes": r.recorded_nodes,
                                    "nodes": r.nodes, "llm_calls": r.llm_calls, "responses": r.responses,
                                    "matches": r.matches, "exact": r.exact, "error": r.error} for r in replayed]}))
    else:
        for r in replayed:
            if not r.exact:
                print(f"{r.problem}: recorded goal={r.recorded_goal} wmq={r.recorded_wmq} nodes={r.recorded_nodes}; "
                      f"replay goal={r.goal} wmq={r.wmq} nodes={r.nodes} ({r.status}, {r.llm_calls} of "
                      f"{r.responses} responses used)" + (f": {r.error}" if r.error and r.status == "error" else ""))
        recorded_goals = sum(r.recorded_goal for r in replayed)
        goals = sum(r.goal for r in replayed)
        shown = ", ".join(f"{k}={v}" for k, v in options.items()) or "default options"
        print(f"{planner} ({shown}; {action_order} action order): goal and WMQ as recorded on "
              f"{matches}/{len(replayed)}, everything (nodes, plan, responses used) on {exact}/{len(replayed)}; "
              f"goal reached {goals} (recorded {recorded_goals})")
    if matches != len(replayed):
        raise fail(f"{len(replayed) - matches} of {len(replayed)} recorded outcomes not reproduced", 1)
