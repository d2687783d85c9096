"""AutoToS's rows for the recorded-runs comparison on Blocksworld: every recorded log replayed,
per setting (model x complex validation) and all together: success, WMQ, LLM calls, tokens
(words of each call's whole conversation) and expansions per problem.

    PYTHONPATH=. .venv/bin/python benchmarks/autotos_comparison.py [--logs DIR] [--smoke] > autotos_rows.json
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from common import options, record, size, skip

from qplan.bench.replay.autotos import comparison_row, read_log, tos_from_log
from qplan.sandbox.jail import Sandbox

LOGS = Path(__file__).resolve().parents[1].parent / "shared" / "autotos" / "src" / "clean_logs" / "blocks"


def main() -> None:
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--logs", type=Path, default=LOGS, help="folders of recorded logs, <model>-<val|noval>_logs")
    args = options(__doc__, parser)
    root = args.logs
    if not root.is_dir():
        skip(f"no AutoToS logs at {root} (../shared/autotos)")
        return
    rows = {}
    folders = sorted(p for p in root.iterdir() if p.is_dir())[: size(None, 1)]  # --smoke: one setting
    with Sandbox() as box:
        for folder in folders:
            logs = chosen(folder)
            if logs:
                rows[folder.name.removesuffix("_logs")] = comparison_row(logs, sandbox=box)
                print(folder.name, {k: v for k, v in rows[folder.name.removesuffix('_logs')].items()
                                    if k != "per_log"}, file=sys.stderr, flush=True)
        # ToS: the same runs' first two replies, no tests.
        for folder in folders:
            runs = [tos_from_log(log, sandbox=box).summary() for log in chosen(folder)]
            if runs:
                problems = 502 * len(runs)
                rows["tos:" + folder.name.removesuffix("_logs")] = {
                    "planner": "tos", "runs": len(runs), "problems": problems,
                    "success": round(sum(r["success"] for r in runs) / problems, 4),
                    "wmq_per_problem": round(sum(r["wmq"] for r in runs) / problems, 3),
                    "llm_calls_per_problem": round(sum(r["llm_calls"] for r in runs) / problems, 5),
                    "tokens_per_problem": round(sum(r["prompt_words"] + r["reply_words"] for r in runs) / problems, 2),
                    "expansions_per_problem": round(sum(r["expansions"] for r in runs) / problems, 2),
                    "per_log": runs}
    for name, row in rows.items():
        record(f"{name} success per problem", row["success"], "share", note=f"{row.get('runs', '?')} runs")
        record(f"{name} WMQ per problem", row["wmq_per_problem"], "WMQ")
    print(json.dumps(rows, indent=1))


def chosen(folder: Path) -> list[Path]:
    """Every log of a setting; under --smoke one, a run that stopped before the search where
    there is one (its replay searches none of the 502 instances; ToS from it still does)."""
    logs = sorted(folder.glob("*.txt"))
    if size(True, False):  # the full run
        return logs
    return sorted(logs, key=searched)[:1]  # False first; sorted() keeps the names' order among equals


def searched(log: Path) -> bool:
    """Whether the recorded run got to the search (its outcome line, 'Success: N, failure: M, ...')."""
    return any(line.startswith("Success: ") for line in read_log(log).system)


if __name__ == "__main__":
    main()
