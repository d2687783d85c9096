"""qplan replay RESULTS.json: replay a PlanBench results file and compare with its recording."""

from __future__ import annotations

import json
from pathlib import Path

from qplan.cli.errors import fail


def replay_planbench(results: Path, problems: Path | None, json_out: bool) -> None:
    from qplan.bench.replay.planbench import replay_results

    replay = replay_results(results, problems)
    summary = replay.summary()
    if not json_out:
        for row in replay.rows:
            if not row.reproduced:
                print(f"instance {row.instance}: " + "; ".join(row.differences()))
        shown = ", ".join(f"{k}={v}" for k, v in replay.settings.options.items() if k != "example_plans")
        extra = ""
        if replay.settings.planner == "backprompt":
            extra = f", feedback {summary['feedback_same']}, rounds {summary['rounds_same']}"
        print(f"{results.name} ({replay.settings.planner} {shown}): reproduced {summary['reproduced']}/"
              f"{summary['total']} (prompt {summary['prompt_same']}, plan {summary['plan_same']}, verdict "
              f"{summary['verdict_same']}{extra}); correct {summary['correct']} (recorded "
              f"{summary['recorded_correct']})"
              + (f"; {summary['skipped']} rows PlanBench did not judge (no reply) left out" if summary["skipped"] else ""))
    else:
        print(json.dumps(summary))
    if summary["reproduced"] != summary["total"]:
        raise fail(f"{summary['total'] - summary['reproduced']} of {summary['total']} recorded problems "
                   "not reproduced", 1)
