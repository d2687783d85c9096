"""Bench progress: a rich bar in a terminal, one plain line per run otherwise (stderr)."""

from __future__ import annotations

import sys
import time
from pathlib import Path

from qplan.bench.driver import Tally
from qplan.core.records import RunResult


def _stats(t: Tally) -> str:
    cost = f"${t.cost:.4f}" + ("+?" if t.cost_unknown else "")
    return (f"ok {t.successes}/{t.done}  wmq {t.mean_wmq:.1f}  calls {t.llm_calls}  "
            f"tok {t.tokens / 1000:.1f}k  {cost}")


class BenchProgress:
    def __init__(self):
        self.live = sys.stderr.isatty()
        self._progress = None
        self._task = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self._progress is not None:
            self._progress.stop()
        return False

    def start(self, tally: Tally) -> None:
        todo = tally.total - tally.skipped
        if not self.live:
            print(f"bench: {tally.total} runs, {tally.skipped} already done, {todo} to run", file=sys.stderr)
            return
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeRemainingColumn,
        )

        self._progress = Progress(TextColumn("[bold]bench"), BarColumn(), MofNCompleteColumn(),
                                  TextColumn("{task.fields[stats]}"), TimeRemainingColumn(),
                                  console=Console(stderr=True), transient=False)
        self._progress.start()
        self._task = self._progress.add_task("bench", total=todo, stats="")

    def launch(self, spec) -> None:
        """A run starts: without a bar, say so, so a long first run does not look like a hang."""
        if self._progress is None:
            print(f"  start {spec.label}", file=sys.stderr, flush=True)

    def update(self, result: RunResult, tally: Tally) -> None:
        if self._progress is not None:
            self._progress.update(self._task, advance=1, stats=_stats(tally))
            return
        elapsed = time.monotonic() - tally.started
        left = tally.total - tally.skipped - tally.done
        eta = elapsed / tally.done * left if tally.done else 0
        where = f"{result.domain} {Path(result.problem).name}"
        print(f"[{tally.done}/{tally.total - tally.skipped}] {result.planner} s{result.seed} {where}: "
              f"{result.status} wmq {result.wmq} | {_stats(tally)} | eta {eta:.0f}s", file=sys.stderr, flush=True)
