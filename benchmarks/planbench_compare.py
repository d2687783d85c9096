"""PlanBench's recorded GPT-4 runs (I/O one-shot and zero-shot, back-prompting) beside the paper's
recorded runs (Boomerang, ToI-DFS, ToI-BFS, ReAct, Fast Downward) on the same Blocksworld problems.

PlanBench's runs are replayed through qplan's ``planbench`` and ``backprompt`` planners with the
recorded replies, so their WMQ is counted by qplan's oracle (a round's rollout up to its first
failure; under ``unique`` accounting a transition already executed is free; ``strict`` charges
every checked step, PlanBench's VAL-on-the-whole-plan count). The paper's methods are read from
its results tables (``../shared/paper_runs/*__results.csv``: reached_goal, edges expanded = WMQ)
and, for LLM calls and prompt tokens, from its transcripts (a sample of problems). Prompt tokens
are counted with GPT-4's tokenizer (litellm's bundled cl100k) over every message of every call.

AutoToS's recorded runs (``../shared/autotos/src/clean_logs/blocks``, GPT-4 and Llama-3.1-70B,
with and without complex validation) are replayed through qplan's AutoToS loop, and ToS from
the same runs' first two replies; their rows sit in both tables, on the same problems (AutoToS's
instances are PlanBench's generated_basic files by the same names). A run's LLM calls, prompt
tokens and unit tests' WMQ are spread over the 502 problems it solves at once; each problem adds
its plan check's WMQ (``qplan.bench.replay.autotos.comparison_row``).

    python benchmarks/planbench_compare.py               # both tables (about an hour: AutoToS's 20 logs and ToS on each)
    python benchmarks/planbench_compare.py --no-autotos  # PlanBench and the paper only (about 2 minutes)
"""

from __future__ import annotations

import csv
import json
import os
import time
from pathlib import Path

from common import SHARED, options, record, size, skip

from qplan.bench.replay.planbench import replay_results

AUTOTOS_LOGS = SHARED / "autotos" / "src" / "clean_logs" / "blocks"
MODELS = {"gpt4": "GPT-4", "llama3.1-70b": "Llama-3.1-70B"}  # AutoToS's folder names; others shown as named

BUDGET = 20
RUNS = SHARED / "planbench_runs" / "blocksworld" / "gpt-4_chat"
PAPER = SHARED / "paper_runs"
METHODS = {"Boomerang": ("boomerang", "boomerang"), "ReAct": ("ReAct", "react"), "ToI-DFS": ("ToI-DFS", "toi_dfs"),
           "ToI-BFS": ("ToI-BFS", "toi_bfs"), "Fast Downward (A*, LM-cut)": ("classical", None)}
# The paper's own figures on its 600 problems (success within 20 WMQ, mean WMQ, LLM calls, tokens).
PUBLISHED = {"Boomerang": "0.78, 12.15, 5.69, 38,236", "ReAct": "0.52, 13.06, 13.69, 51,263",
             "ToI-DFS": "0.37, 16.91, 28.32, 23,454", "ToI-BFS": "0.29, 17.95, 39.58, 32,163",
             "Fast Downward (A*, LM-cut)": "0.63, 14.67, —, —", "I/O (paper's prompt)": "—, —, 1.00, 584"}


def counter():
    os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
    import litellm

    litellm.suppress_debug_info = True
    return lambda messages: int(litellm.token_counter(model="gpt-4", messages=messages))


def paper_table() -> dict[str, dict[str, tuple[bool, int]]]:
    """method -> problem key (instance-N, 3_instance-N) -> (reached goal, WMQ), both runs merged."""
    out: dict[str, dict[str, tuple[bool, int]]] = {}
    for label, (prefix, _) in METHODS.items():
        rows: dict[str, tuple[bool, int]] = {}
        for path in sorted(PAPER.glob(f"{prefix}__*__results.csv")):
            with path.open(newline="") as handle:
                for row in csv.DictReader(handle):
                    rows[row["instance"]] = (row["reached_goal"] == "True", int(row["total_edges_expanded"]))
        out[label] = rows
    return out


def transcripts_stats(stem: str, keys: set[str], count) -> tuple[float | None, float | None, int]:
    """(mean LLM calls, mean prompt tokens, problems) over the transcripts of problems in ``keys``."""
    path = PAPER / f"{stem}_blocksworld_transcripts.jsonl"
    if not path.is_file():
        return None, None, 0
    calls, tokens, n, with_prompts = 0, 0, 0, 0
    for line in path.read_text().splitlines():
        row = json.loads(line)
        if row.get("instance") not in keys:
            continue
        n += 1
        calls += len(row["responses"])
        prompts = [c["prompt"] for c in row.get("calls") or [] if not c.get("skip") and c.get("prompt")]
        if prompts:
            with_prompts += 1
            tokens += sum(count([{"role": "user", "content": p}]) for p in prompts)
    return (calls / n if n else None), (tokens / with_prompts if with_prompts else None), n


def fmt(value, digits=2) -> str:
    return "—" if value is None else f"{value:.{digits}f}"


def replay_line(label: str, rows, count, keep) -> str:
    rows = [r for r in rows if keep(r.instance)]
    n = len(rows)
    ok = sum(r.correct for r in rows)
    within = sum(r.correct and r.wmq <= BUDGET for r in rows)
    wmq = sum(r.wmq for r in rows) / n
    calls = sum(r.llm_calls for r in rows) / n
    tokens = sum(count(m) for r in rows for m in r.requests) / n
    return f"| {label} | {n} | {ok / n:.3f} | {within / n:.3f} | {wmq:.2f} | {calls:.2f} | {tokens:,.0f} | — | |"


def autotos_replays(root, smoke: bool) -> dict[str, dict]:
    """Setting (``gpt4-val``, ...) -> its model, whether it validates, and its AutoToS and ToS replays."""
    from qplan.bench.replay.autotos import read_log, replay_log, tos_from_log
    from qplan.sandbox.jail import Sandbox

    def searched(log) -> bool:  # the recorded run got to its search (its outcome line)
        return any(line.startswith("Success: ") for line in read_log(log).system)

    settings = {}
    folders = sorted(p for p in root.iterdir() if p.is_dir() and p.name.endswith("_logs"))
    with Sandbox() as box:
        for folder in folders[:1] if smoke else folders:
            logs = sorted(folder.glob("*.txt"))
            if smoke:  # one run that stopped before its search: its replay searches nothing (ToS's does)
                logs = sorted(logs, key=searched)[:1]
            if not logs:
                continue
            model, _, validation = folder.name.removesuffix("_logs").rpartition("-")
            started = time.perf_counter()
            settings[folder.name.removesuffix("_logs")] = {
                "model": MODELS.get(model, model), "complex_validation": validation == "val",
                "autotos": [replay_log(log, sandbox=box) for log in logs],
                "tos": [tos_from_log(log, sandbox=box) for log in logs]}
            print(f"{folder.name}: {len(logs)} logs replayed in {time.perf_counter() - started:.0f} s", flush=True)
    return settings


def autotos_lines(settings: dict[str, dict], keys: set[str], count) -> list[str]:
    """AutoToS's rows per setting, then ToS's per model (its runs do not depend on the validation)."""
    from qplan.bench.replay.autotos import comparison_row

    def line(label: str, replays) -> str:
        row = comparison_row(replays, keep=keys, count=count, budget=BUDGET)
        if row["timed_out"]:  # their counts depend on this machine's speed
            label += f" ({row['timed_out']} searches stopped at the time limit)"
        return (f"| {label} | {row['runs']} × {len(keys)} | {row['success']:.3f} | {row['success_within']:.3f} | "
                f"{row['wmq_per_problem']:.2f} | {row['llm_calls_per_problem']:.4f} | "
                f"{row['tokens_per_problem']:,.1f} | {row['expansions_per_problem']:,.1f} | |")

    lines = []
    for setting in settings.values():
        check = "complex validation" if setting["complex_validation"] else "no complex validation"
        lines.append(line(f"AutoToS ({setting['model']}, {check})", setting["autotos"]))
    for model in sorted({s["model"] for s in settings.values()}):
        runs = [r for s in settings.values() if s["model"] == model for r in s["tos"]]
        lines.append(line(f"ToS ({model}, the same runs' first replies, no tests)", runs))
    return lines


def autotos_json(settings: dict[str, dict], keys: set[str], count) -> dict:
    from qplan.bench.replay.autotos import comparison_row

    out = {}
    for name, setting in settings.items():
        for planner in ("autotos", "tos"):
            replays = setting[planner]
            out[f"{planner}:{name}"] = {
                "planner": planner, "model": setting["model"], "complex_validation": setting["complex_validation"],
                "all_502": comparison_row(replays, count=count, budget=BUDGET),
                "common_problems": comparison_row(replays, keep=keys, count=count, budget=BUDGET),
                "per_log": [r.summary() for r in replays]}
    return out


def paper_lines(paper, keys: set[str], count) -> list[str]:
    lines = []
    for label, (_, stem) in METHODS.items():
        rows = [paper[label][k] for k in sorted(keys) if k in paper[label]]
        n = len(rows)
        if not n:
            continue
        calls, tokens, sample = transcripts_stats(stem, keys, count) if stem else (None, None, 0)
        note = f" (calls, tokens: {sample} transcripts)" if sample else ""
        lines.append(f"| {label}{note} | {n} | {sum(g for g, _ in rows) / n:.3f} | "
                     f"{sum(g and w <= BUDGET for g, w in rows) / n:.3f} | {sum(w for _, w in rows) / n:.2f} | "
                     f"{fmt(calls)} | {fmt(tokens, 0)} | — | {PUBLISHED.get(label, '')} |")
    return lines


HEAD = ("| method | problems | success | success within 20 WMQ | mean WMQ | LLM calls | prompt tokens | expansions | "
        "published (success@20, WMQ, calls, tokens) |\n|---|---|---|---|---|---|---|---|---|")


def main() -> None:
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--no-autotos", action="store_true", help="leave out AutoToS's and ToS's rows")
    parser.add_argument("--autotos-logs", type=Path, default=AUTOTOS_LOGS,
                        help="AutoToS's recorded Blocksworld runs, in <model>-<val|noval>_logs folders")
    parser.add_argument("--autotos-json", type=Path, help="also write AutoToS's and ToS's rows, per log, as JSON")
    args = options(__doc__, parser)
    if not RUNS.is_dir() or not PAPER.is_dir():
        skip(f"{RUNS} or {PAPER} is absent (they live in ../shared beside the checkout)")
        return
    started = time.perf_counter()
    count = counter()
    paper = paper_table()
    limit = size(None, 8)  # --smoke: the first rows of each file
    one = replay_results(RUNS / "task_1_plan_generation.json", limit=limit).rows
    zero = replay_results(RUNS / "task_1_plan_generation_zero_shot.json", limit=limit).rows
    one_pddl = replay_results(RUNS / "task_1_plan_generation_pddl.json", limit=limit).rows
    zero_pddl = replay_results(RUNS / "task_1_plan_generation_zero_shot_pddl.json", limit=limit).rows
    loop = replay_results(RUNS / "task_1_plan_generation_backprompting.json", limit=limit).rows
    loop_strict = replay_results(RUNS / "task_1_plan_generation_backprompting.json", accounting="strict",
                                 limit=limit).rows
    replayed = sum(map(len, (one, zero, one_pddl, zero_pddl, loop, loop_strict)))
    record("PlanBench recorded problems replayed per second", replayed / (time.perf_counter() - started), "/s")
    record("back-prompting mean WMQ, unique accounting", sum(r.wmq for r in loop) / len(loop), "WMQ",
           "strict accounting (VAL per round)", baseline=sum(r.wmq for r in loop_strict) / len(loop_strict))

    settings = {}
    if not args.no_autotos and args.autotos_logs.is_dir():
        settings = autotos_replays(args.autotos_logs, smoke=size(False, True))
    elif not args.no_autotos:
        print(f"no AutoToS logs at {args.autotos_logs}: their rows are left out")

    common = set(range(2, 501))  # in every PlanBench I/O file and in the paper's 600
    keys = {f"instance-{i}" for i in common}
    print(f"\n## PlanBench's I/O runs and the paper's methods on {len(common)} Blocksworld problems "
          "(generated_basic instance-2..500)\n")
    print(HEAD)
    for label, rows in (("PlanBench I/O one-shot, English (GPT-4)", one),
                        ("PlanBench I/O zero-shot, English (GPT-4)", zero),
                        ("PlanBench I/O one-shot, PDDL (GPT-4)", one_pddl),
                        ("PlanBench I/O zero-shot, PDDL (GPT-4)", zero_pddl)):
        print(replay_line(label, rows, count, lambda i: i in common))
    print("\n".join(paper_lines(paper, keys, count)))
    print("\n".join(autotos_lines(settings, keys, count)))
    if settings:
        rows = autotos_json(settings, keys, count)
        for name, row in rows.items():
            record(f"{name} success on the common problems", row["common_problems"]["success"], "share",
                   note=f"{row['common_problems']['runs']} runs")
            record(f"{name} WMQ per problem", row["common_problems"]["wmq_per_problem"], "WMQ")
        if args.autotos_json:
            args.autotos_json.write_text(json.dumps(rows, indent=1) + "\n")

    ids = {r.instance for r in loop}
    loop_keys = {f"instance-{i}" for i in ids}
    print(f"\n## Back-prompting's {len(ids)} problems (generated_basic instance-{min(ids)}..{max(ids)})\n")
    print(HEAD)
    print(replay_line("PlanBench back-prompting (GPT-4), unique accounting", loop, count, lambda i: True))
    print(replay_line("PlanBench back-prompting (GPT-4), strict accounting (VAL per round)", loop_strict, count,
                      lambda i: True))
    print(replay_line("PlanBench I/O one-shot, English (GPT-4)", one, count, lambda i: i in ids))
    print(replay_line("PlanBench I/O zero-shot, English (GPT-4)", zero, count, lambda i: i in ids))
    print("\n".join(paper_lines(paper, loop_keys, count)))
    print("\n".join(autotos_lines(settings, loop_keys, count)))
    rounds = [r.rounds for r in loop]
    print(f"\nback-prompting rounds: mean {sum(rounds) / len(rounds):.2f}, solved within the first round "
          f"{sum(r.correct and r.rounds == 1 for r in loop)}, unsolved after 15 "
          f"{sum(not r.correct for r in loop)}; ({time.perf_counter() - started:.0f} s)")


if __name__ == "__main__":
    main()
