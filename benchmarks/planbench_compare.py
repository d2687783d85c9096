"""PlanBench's recorded GPT-4 runs (I/O one-shot and zero-shot, back-prompting) beside the paper's
recorded runs (Boomerang, ToI-DFS, ToI-BFS, ReAct, Fast Downward) on the same Blocksworld problems.

PlanBench's runs are replayed through qplan's ``planbench`` and ``backprompt`` planners with the
recorded replies, so their WMQ is counted by qplan's oracle (a round's rollout up to its first
failure; under ``unique`` accounting a transition already executed is free; ``strict`` charges
every checked step, PlanBench's VAL-on-the-whole-plan count). The paper's methods are read from
its results tables (``../shared/paper_runs/*__results.csv``: reached_goal, edges expanded = WMQ)
and, for LLM calls and prompt tokens, from its transcripts (a sample of problems). Prompt tokens
are counted with GPT-4's tokenizer (litellm's bundled cl100k) over every message of every call.

    python benchmarks/planbench_compare.py          # both tables (about 2 minutes)
"""

from __future__ import annotations

import csv
import json
import os
import time

from common import SHARED, options, record, size, skip

from qplan.bench.replay.planbench import replay_results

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
    return f"| {label} | {n} | {ok / n:.3f} | {within / n:.3f} | {wmq:.2f} | {calls:.2f} | {tokens:,.0f} | |"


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
                     f"{fmt(calls)} | {fmt(tokens, 0)} | {PUBLISHED.get(label, '')} |")
    return lines


HEAD = ("| method | problems | success | success within 20 WMQ | mean WMQ | LLM calls | prompt tokens | "
        "published (success@20, WMQ, calls, tokens) |\n|---|---|---|---|---|---|---|---|")


def main() -> None:
    options(__doc__)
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
    rounds = [r.rounds for r in loop]
    print(f"\nback-prompting rounds: mean {sum(rounds) / len(rounds):.2f}, solved within the first round "
          f"{sum(r.correct and r.rounds == 1 for r in loop)}, unsolved after 15 "
          f"{sum(not r.correct for r in loop)}; ({time.perf_counter() - started:.0f} s)")


if __name__ == "__main__":
    main()
