"""Replay the paper's recorded runs (Boomerang, ReAct, ToI-DFS, ToI-BFS) through qplan and print,
per method, the recorded outcomes beside the paper profile (recorded and sorted order of
offered actions) and the default profile, then the effect of each paper-profile option:
the profile with that one option set back to qplan's default.

    python benchmarks/paper_replay.py            # tables and option effects
    python benchmarks/paper_replay.py --quick    # tables only
    python benchmarks/paper_replay.py --smoke    # tables of the first few runs of two methods
"""

from __future__ import annotations

import argparse
import time

from common import SHARED, fresh_home, options, record, size, skip

from qplan.bench.replay.paper_runs import replay_transcripts
from qplan.planners import registry

BUDGET = 20
FILES = {"boomerang": "boomerang", "react": "react", "toi-dfs": "toi_dfs", "toi-bfs": "toi_bfs"}


def line(label: str, rows, recorded: bool = False) -> str:
    n = len(rows)
    if recorded:
        goals = sum(r.recorded_goal for r in rows)
        within = sum(r.recorded_goal and r.recorded_wmq <= BUDGET for r in rows)
        mean = sum(r.recorded_wmq for r in rows) / n
        return f"| {label} | — | — | {goals} | {within} | {mean:.2f} |"
    goals = sum(r.goal for r in rows)
    within = sum(r.goal and r.wmq <= BUDGET for r in rows)
    mean = sum(r.wmq for r in rows) / n
    return (f"| {label} | {sum(r.matches for r in rows)}/{n} | {sum(r.exact for r in rows)}/{n} | {goals} | "
            f"{within} | {mean:.2f} |")


def main() -> None:
    parser = argparse.ArgumentParser(description="the paper's recorded runs replayed through qplan")
    parser.add_argument("--quick", action="store_true", help="tables only, not each paper option's effect")
    args = options(__doc__, parser)
    quick = args.quick or size(False, True)
    limit = size(None, 1)
    base = SHARED / "planbench" / "blocksworld"
    if not base.is_dir():
        skip(f"{base} is absent")
    fresh_home()
    from qplan.llm.client import import_litellm

    import_litellm()  # a one-off cost, kept out of the replay rate
    for planner, stem in size(FILES, {k: FILES[k] for k in ("boomerang", "toi-dfs")}).items():
        transcripts = SHARED / "paper_runs" / f"{stem}_blocksworld_transcripts.jsonl"
        if not transcripts.is_file():
            print(f"skipped {planner}: {transcripts} is absent")
            continue
        started = time.perf_counter()
        paper = replay_transcripts(transcripts, base, planner=planner, options={"profile": "paper"}, limit=limit)
        replay_s = time.perf_counter() - started
        sorted_order = replay_transcripts(transcripts, base, planner=planner, options={"profile": "paper"},
                                          action_order="sorted", limit=limit)
        default = replay_transcripts(transcripts, base, planner=planner, options={}, action_order="sorted",
                                     limit=limit)
        print(f"\n{planner}: {len(paper)} recorded problems ({transcripts.name})\n")
        print("| run | goal and WMQ as recorded | everything as recorded | goal reached | success@20 | mean WMQ |")
        print("|---|---|---|---|---|---|")
        print(line("recorded", paper, recorded=True))
        print(line("profile=paper, recorded order", paper))
        print(line("profile=paper, sorted order", sorted_order))
        print(line("default profile", default))
        if planner != "boomerang":
            llm = replay_transcripts(transcripts, base, planner=planner, options={"profile": "paper", "render": "llm"},
                                     limit=limit)
            print(line("profile=paper, recorded order, --render llm", llm))
        record(f"paper_replay.{planner}.as_recorded", sum(r.matches for r in paper), "runs",
               compared_with="recorded runs", baseline=len(paper),
               note="profile=paper, recorded order: goal and WMQ as recorded")
        record(f"paper_replay.{planner}.replays_per_s", len(paper) / replay_s, "/s",
               note="profile=paper, recorded order")
        for label, rows in (("sorted order", sorted_order), ("default profile", default)):
            for r in rows:
                if not r.matches:
                    print(f"    {label}: {r.problem}: recorded goal={r.recorded_goal} wmq={r.recorded_wmq}; "
                          f"qplan goal={r.goal} wmq={r.wmq} ({r.status}, {r.llm_calls} of {r.responses} responses)")
        if not quick:
            print("\n  each option set back to the default, the rest of profile=paper kept (recorded order):")
            for name, (default, _, _) in registry.spec(planner).paper_options().items():
                rows = replay_transcripts(transcripts, base, planner=planner,
                                          options={"profile": "paper", name: default})
                print(f"    {name}={default}: goal and WMQ as recorded on {sum(r.matches for r in rows)}/{len(rows)}"
                      f", everything on {sum(r.exact for r in rows)}/{len(rows)}")
        print(f"  ({time.perf_counter() - started:.0f} s)")


if __name__ == "__main__":
    main()
