"""qplan llm: ask a model once, show the call log, sum tokens and cost."""

from __future__ import annotations

import datetime as dt
import json
import sys
from typing import Annotated

import typer

from qplan.cli import options as opt
from qplan.cli.errors import clean_exit
from qplan.cli.safe_text import printable

app = typer.Typer(help="The LLM layer: one-off calls, the call log and usage totals.", no_args_is_help=True,
                  rich_markup_mode=None)


def _when(at: float) -> str:
    return dt.datetime.fromtimestamp(at).strftime("%Y-%m-%d %H:%M:%S")


def _short(text: str | None, width: int = 60) -> str:
    flat = printable(" ".join((text or "").split()))
    return flat if len(flat) <= width else flat[: width - 1] + "…"


@app.command("ask")
@clean_exit
def ask(
    model: Annotated[str, typer.Argument(help="litellm model string, e.g. local/gemma3-270m or openai/gpt-4o.")],
    prompt: Annotated[str, typer.Argument(help="The user message.")],
    temperature: Annotated[float, typer.Option("--temperature", "-t")] = 0.0,
    max_tokens: Annotated[int | None, typer.Option("--max-tokens")] = 128,
    seed: opt.Seed = 0,
    api_base: opt.ApiBase = None,
    api_key: opt.ApiKey = None,
    cache: opt.Cache = "on",
    json_out: opt.Json = False,
) -> None:
    """Send one message and print the reply (goes through the cache and the call log)."""
    from qplan.llm.client import LLMClient, LLMSettings

    client = LLMClient(LLMSettings(cache=cache, api_base=api_base, api_key=api_key), run_id="ask")
    done = client.complete([{"role": "user", "content": prompt}], model, temperature=temperature,
                           seed=seed, max_tokens=max_tokens)
    if json_out:
        print(done.model_dump_json())
        return
    print(done.text)
    cost = "unknown" if done.cost_usd is None else f"${done.cost_usd:.6f}"
    print(f"[{done.prompt_tokens}+{done.completion_tokens} tokens, {cost}, {done.latency_s:.2f} s"
          f"{', cached' if done.cached else ''}]", file=sys.stderr)


@app.command("log")
@clean_exit
def log(
    limit: Annotated[int, typer.Option("--limit", "-n", min=1)] = 20,
    run: Annotated[str | None, typer.Option("--run", help="Only calls of this run id.")] = None,
    model: Annotated[str | None, typer.Option("--model", "-m", help="Only calls to this model.")] = None,
    full: Annotated[bool, typer.Option("--full", help="Print whole prompts and replies.")] = False,
    json_out: opt.Json = False,
) -> None:
    """The most recent model calls, newest first (hits, misses and failures)."""
    from qplan.llm.secrets import redact, redact_value
    from qplan.llm.store import Store

    rows = Store().calls(limit=limit, run_id=run, model=model)
    for row in rows:  # rows written before replies were redacted, or keys set since
        row.messages = redact_value(row.messages)
        row.params = redact_value(row.params)
        row.response = None if row.response is None else redact(row.response)
        row.error = None if row.error is None else redact(row.error)
    if json_out:
        for row in rows:
            print(json.dumps(row.__dict__))
        return
    for row in rows:
        status = "error" if row.error else ("hit" if row.cached else "call")
        cost = "?" if row.cost_usd is None else f"${row.cost_usd:.5f}"
        print(f"#{row.id} {_when(row.at)} {printable(row.model)} [{status}] run={printable(row.run_id or '-')} "
              f"{row.prompt_tokens}+{row.completion_tokens} tok {cost} {row.latency_s:.2f}s")
        prompt = row.messages[-1]["content"] if row.messages else ""
        if full:
            # Replies are the model's text: control characters are shown escaped, never sent raw.
            print("  prompt:\n" + "\n".join("    " + printable(line) for line in str(prompt).splitlines()))
            print("  reply:\n" + "\n".join("    " + printable(line)
                                            for line in (row.response or row.error or "").splitlines()))
        else:
            print(f"  > {_short(prompt)}")
            print(f"  < {_short(row.response if row.response is not None else row.error)}")


@app.command("stats")
@clean_exit
def stats(
    run: Annotated[str | None, typer.Option("--run", help="Only calls of this run id.")] = None,
    json_out: opt.Json = False,
) -> None:
    """Calls, cache hits, tokens and cost per model. Cost is 'unknown' when any call's price is."""
    from qplan.llm.store import Store

    rows = Store().stats(run_id=run)
    if json_out:
        print(json.dumps(rows))
        return
    if not rows:
        print("no model calls logged")
        return
    print(f"{'model':<40} {'calls':>6} {'hits':>6} {'errors':>6} {'prompt':>9} {'completion':>10} {'cost':>10}")
    for r in rows:
        cost = "unknown" if r["cost_usd"] is None else f"${r['cost_usd']:.4f}"
        print(f"{r['model']:<40} {r['calls']:>6} {r['cache_hits']:>6} {r['errors']:>6} {r['prompt_tokens']:>9} "
              f"{r['completion_tokens']:>10} {cost:>10}")
