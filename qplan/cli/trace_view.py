"""Rendering a trace for a person."""

from __future__ import annotations

from collections.abc import Callable

from rich.console import Console
from rich.panel import Panel

from qplan.cli.display import escape, query_line
from qplan.core.records import LLMCallEvent, NoteEvent, QueryEvent, StepEvent, Trace


class TraceView:
    def __init__(self, trace: Trace, full: bool = False, console: Console | None = None):
        self.trace = trace
        self.full = full
        self.console = console or Console()

    def header(self) -> None:
        t = self.trace
        model = f" with {t.model}" if t.model else ""
        budget = "∞" if t.budget is None else t.budget
        self.console.print(f"[bold]{escape(t.problem)}[/bold] ({escape(t.domain)}): {escape(t.planner)}{escape(model)}, "
                           f"budget {budget}, accounting {t.accounting}", highlight=False)
        self.console.print("start state:\n  " + "\n  ".join(escape(f) for f in t.states[0]) if t.states else "")

    def show(self, pause: Callable[[], bool] | None = None) -> None:
        self.header()
        for event in self.trace.events:
            self.event(event)
            if pause is not None and not pause():
                return
        status = self.trace.config.status if self.trace.config else None
        if status:
            plan = self.trace.config.plan or []
            self.console.print(f"[bold]end:[/bold] {status}, plan of {len(plan)} steps: {escape(', '.join(plan))}",
                               highlight=False)

    def event(self, event) -> None:
        c = self.console
        if isinstance(event, QueryEvent):
            c.print(query_line(event), highlight=False)
        elif isinstance(event, LLMCallEvent):
            title = (f"llm {event.purpose} · step {event.step} · attempt {event.attempt} · {event.model} · "
                     f"{event.prompt_tokens}+{event.completion_tokens} tokens"
                     + (" · cached" if event.cached else ""))
            messages = event.messages if self.full else event.messages[-1:]
            body = "\n\n".join(f"[dim]{escape(m['role'])}:[/dim] {escape(m['content'])}" for m in messages)
            c.print(Panel(body + "\n\n[bold]reply:[/bold] " + escape(event.text), title=escape(title),
                          title_align="left"), highlight=False)
        elif isinstance(event, StepEvent):
            parts = [f"step {event.index}"]
            if event.proposal:
                parts.append("proposed " + ", ".join(event.proposal))
            if event.failed_index is not None:
                parts.append(f"failed at index {event.failed_index}")
            if event.reached_goal:
                parts.append("reached the goal")
            c.print("  [yellow]" + escape(" · ".join(parts)) + "[/yellow]", highlight=False)
            if event.feedback:
                c.print("    feedback: " + escape(event.feedback), highlight=False)
        elif isinstance(event, NoteEvent):
            c.print("  [dim]" + escape(event.text) + "[/dim]", highlight=False)
