"""Human output: a live line per world-model query and a closing summary (rich)."""

from __future__ import annotations

from rich.console import Console
from rich.markup import escape as _markup_escape
from rich.table import Table

from qplan.cli.safe_text import printable
from qplan.core.records import Event, LLMCallEvent, NoteEvent, QueryEvent, RunResult, StepEvent


def escape(text: str) -> str:
    """Text from a run (model replies, feedback, file names) safe for the terminal: control
    characters shown escaped, rich markup shown as written."""
    return _markup_escape(printable(str(text), keep_newlines=True))


def query_line(event: QueryEvent, budget: str | None = None) -> str:
    """One query and its answer, with rich markup: used live and in replays."""
    q, r = event.query, event.response
    if r.error:
        what = f"[red]refused[/red]{' (charged)' if r.charged else ''}: [dim]{escape(r.error)}[/dim]"
    else:
        what = f"→ s{r.next_state_id}" + (" [cyan](memory)[/cyan]" if r.cached else "")
    count = f"{event.wmq_after:>3}" + (f"/{budget}" if budget is not None else "")
    return f"  query  wmq {count}  s{q.state_id} [bold]{escape(q.action)}[/bold] {what}"


def step_line(event: StepEvent) -> str:
    """The end of one decision: what was proposed and what became of it."""
    what = []
    if event.data.get("unparseable"):
        what.append("[red]reply unreadable[/red]")
    if event.proposal:
        what.append(f"proposed {len(event.proposal)} action{'s' if len(event.proposal) != 1 else ''}")
    if event.failed_index is not None:
        what.append(f"refused at index {event.failed_index}")
    if event.reached_goal:
        what.append("[green]goal reached[/green]")
    return f"  [yellow]decision {event.index + 1}[/yellow] " + (", ".join(what) or "done")


class LiveTrace:
    """Prints each event as the oracle records it."""

    def __init__(self, console: Console, budget: int | None):
        self.console = console
        self.budget = "∞" if budget is None else str(budget)

    def __call__(self, event: Event) -> None:
        if isinstance(event, QueryEvent):
            self.console.print(query_line(event, self.budget), highlight=False)
        elif isinstance(event, NoteEvent):
            self.console.print(f"  [dim]{escape(event.text)}[/dim]", highlight=False)
        elif isinstance(event, LLMCallEvent):
            decision = "" if event.step is None else f"decision {event.step + 1} "
            again = f" format re-prompt {event.attempt}" if event.attempt else ""
            self.console.print(
                f"  [magenta]llm[/magenta] {decision}{escape(event.purpose)}{again} {escape(event.model)} "
                f"({event.prompt_tokens}+{event.completion_tokens} tokens)", highlight=False)
        elif isinstance(event, StepEvent):
            self.console.print(step_line(event), highlight=False)


def summary_table(result: RunResult) -> Table:
    table = Table(show_header=False, box=None, pad_edge=False)
    table.add_column(style="bold")
    table.add_column()
    colour = "green" if result.success else "red"
    optimal = "" if result.optimal_length is None else f" (optimal {result.optimal_length})"
    rows = [
        ("problem", f"{result.problem} ({result.domain})"),
        ("planner", result.planner + (f" with {result.model}" if result.model else "")),
        ("status", f"[{colour}]{result.status}[/{colour}]" + ("" if result.success else "  (not a success)")),
        ("wmq", f"{result.wmq} of budget {result.budget if result.budget is not None else '∞'} ({result.accounting})"),
        ("plan", f"{result.plan_length} steps{optimal}"
                 + ("" if result.plan_cost in (None, result.plan_length) else f", total cost {result.plan_cost}")),
        ("world", result.world_model or "-"),
    ]
    if result.search_stats:
        s = result.search_stats
        rows.append(("search", f"expanded {s.expanded}, generated {s.generated}, evaluated {s.evaluated}"))
    if result.llm_calls:
        cost = "unknown" if result.cost_usd is None else f"${result.cost_usd:.4f}"
        rows.append(("llm", f"{result.llm_calls} calls, {result.prompt_tokens}+{result.completion_tokens} tokens, {cost}"))
    if result.error:
        rows.append(("error", result.error))
    rows.append(("time", f"{result.wall_s:.2f} s" + _split(result)))
    for key, value in rows:
        # Only the status cell carries markup; everything else is shown literally.
        table.add_row(key, value if key == "status" else escape(value))
    return table


def _split(result) -> str:
    """Where the time went: in the world model and in the language model."""
    if result.world_s is None:
        return ""
    return f" (world model {result.world_s:.2f} s, language model {result.llm_s or 0.0:.2f} s)"
