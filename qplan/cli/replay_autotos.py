"""qplan replay LOG.txt: a recorded AutoToS run replayed and compared (qplan.bench.replay.autotos)."""

from __future__ import annotations

import json
from pathlib import Path

import typer

from qplan.cli.errors import fail


def replay_autotos(log: Path, problems: Path | None, json_out: bool, time_scale: float = 1.0) -> None:
    from qplan.bench.replay.autotos import render, replay_log

    replayed = replay_log(log, problems, time_scale=time_scale)
    for line in render(replayed):
        typer.echo(line, err=json_out)
    if json_out:
        print(json.dumps(replayed.summary()))
    if not replayed.reproduced:
        raise fail(f"{log} is not reproduced ({len(replayed.differences)} differences)", 1)
