"""Replay the paper's recorded GPT-4-turbo Boomerang responses through qplan and print the
aggregate beside the paper's recorded results tables; the replay rate (recorded runs per
second) is the figure.

    python benchmarks/paper_boomerang_replay.py [--smoke]
"""

from __future__ import annotations

import csv
import time

from common import SHARED, fresh_home, options, record, size, skip

from qplan.bench.replay.paper_runs import replay_transcripts

BUDGET = 20


def recorded_tables() -> list[tuple[str, int, int, float]]:
    rows = []
    for path in sorted((SHARED / "paper_runs").glob("*__results.csv")):
        method = path.name.split("__")[0]
        records = list(csv.DictReader(path.open()))
        rows.append((method, path.name.split("__")[1], records))
    return rows


def summary(rows):
    solved = sum(1 for r in rows if r["reached_goal"] == "True" and int(r["total_edges_expanded"]) <= BUDGET)
    mean = sum(int(r["total_edges_expanded"]) for r in rows) / len(rows)
    return solved, len(rows), mean


def main() -> None:
    options(__doc__)
    limit = size(None, 2)
    # The replayed calls go to a throwaway cache and log, not the user's own ~/.local/share/qplan.
    fresh_home()
    from qplan.llm.client import import_litellm

    import_litellm()  # a one-off cost, kept out of the replay rate
    transcripts = SHARED / "paper_runs" / "boomerang_blocksworld_transcripts.jsonl"
    if not transcripts.is_file():
        skip(f"{transcripts} is absent")
    print("Recorded results tables (../shared/paper_runs):")
    by_method: dict[str, list] = {}
    for method, run, records in recorded_tables():
        solved, total, mean = summary(records)
        by_method.setdefault(method, []).extend(records)
        print(f"  {method:<10} {run:<26} success@20 {solved}/{total} = {solved / total:.3f}  mean WMQ {mean:.2f}")
    for method, records in by_method.items():
        solved, total, mean = summary(records)
        print(f"  {method:<10} {'both runs':<26} success@20 {solved}/{total} = {solved / total:.3f}  mean WMQ {mean:.2f}")
    print("  (paper: Boomerang 0.85 / 10.67 in the appendix table, 0.78 / 12.15 in the main text)")
    print()
    base = SHARED / "planbench" / "blocksworld"
    for mode in ("paper", "tolerant"):
        started = time.perf_counter()
        replayed = replay_transcripts(transcripts, base, parse=mode, limit=limit)
        elapsed = time.perf_counter() - started
        match = sum(r.matches for r in replayed)
        ours = sum(r.goal and r.wmq <= BUDGET for r in replayed)
        rec = sum(r.recorded_goal and r.recorded_wmq <= BUDGET for r in replayed)
        mean = sum(r.wmq for r in replayed) / len(replayed)
        rec_mean = sum(r.recorded_wmq for r in replayed) / len(replayed)
        print(f"qplan replay, parse={mode}: outcome (goal and WMQ) matches {match}/{len(replayed)}; "
              f"success@20 {ours}/{len(replayed)} (recorded {rec}); mean WMQ {mean:.2f} (recorded {rec_mean:.2f})")
        record(f"paper_boomerang.{mode}.replays_per_s", len(replayed) / elapsed, "/s",
               note=f"{len(replayed)} recorded runs replayed through qplan, parse={mode}")
        record(f"paper_boomerang.{mode}.outcomes_as_recorded", match, "runs", compared_with="recorded runs",
               baseline=len(replayed), note="goal and WMQ as in the paper's transcripts")
        for r in replayed:
            if not r.matches:
                print(f"    {r.problem}: recorded goal={r.recorded_goal} wmq={r.recorded_wmq}; "
                      f"qplan goal={r.goal} wmq={r.wmq} ({r.status}, {r.llm_calls} of {r.responses} responses)")


if __name__ == "__main__":
    main()
