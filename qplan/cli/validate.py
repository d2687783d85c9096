"""qplan validate: replay a plan through the world model (and, with --val, through VAL)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from qplan.cli import options as opt
from qplan.cli.errors import clean_exit, fail


@clean_exit
def validate(
    domain: Annotated[Path, typer.Argument(help="PDDL domain file.")],
    problem: Annotated[Path, typer.Argument(help="PDDL problem file.")],
    plan: Annotated[Path, typer.Argument(help="Plan file: one action per line, (stack a b) or stack(a,b).")],
    val: Annotated[bool, typer.Option("--val", help="Also run KCL's VAL Validate and compare.")] = False,
    json_out: opt.Json = False,
    world: opt.World = "auto",
) -> None:
    """Say whether a plan is valid, or the first step that fails and why, or which goals stay unmet."""
    from qplan.core.plans import check_plan
    from qplan.domains.backends import WORLDS
    from qplan.domains.load import load_problem
    from qplan.domains.validate import read_plan_file, run_val

    plan_text = read_plan_file(plan)
    opt.choice(world, WORLDS, "world model")
    loaded = load_problem(problem, domain, world)
    verdict = check_plan(loaded.world, plan_text.actions)
    payload = verdict.model_dump()
    payload["world_model"] = loaded.backend
    if verdict.failed_step is not None:
        payload["failed_line"] = plan_text.lines[verdict.failed_step - 1]
    val_verdict = run_val(domain, problem, plan_text.actions) if val else None
    if val_verdict is not None:
        payload["val_valid"] = val_verdict.valid
        payload["val_agrees"] = val_verdict.valid == verdict.valid
    if json_out:
        print(json.dumps(payload))
    else:
        from qplan.cli.safe_text import printable

        print(printable(verdict.summary()))
        if val_verdict is not None:
            agree = "agrees" if val_verdict.valid == verdict.valid else "DISAGREES"
            print(f"VAL: {'valid' if val_verdict.valid else 'invalid'} ({agree})")
    if not verdict.valid:
        raise typer.Exit(1)
    if val_verdict is not None and not val_verdict.valid:
        raise fail("VAL rejects a plan the world model accepts", 1)
