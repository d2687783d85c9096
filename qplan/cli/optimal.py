"""qplan optimal: optimal plan lengths for a folder of PDDL problems (Fast Downward, A* + LM-cut)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from qplan.cli import options as opt
from qplan.cli.errors import clean_exit, fail

TimeLimit = Annotated[float, typer.Option("--time-limit", min=1, help="Seconds Fast Downward may take per problem.")]


@clean_exit
def optimal(
    paths: Annotated[list[Path], typer.Argument(help="PDDL problem files or folders.")],
    time_limit: TimeLimit = 60.0,
    domain: opt.DomainFile = None,
    json_out: opt.Json = False,
) -> None:
    """Compute optimal plan lengths (A* with LM-cut) and keep them beside the problems (qplan-optimal.json).

    Later benches and reports read them as the optimality column; problems that run out of time say so.
    """
    results = compute(paths, time_limit, domain, quiet=json_out)
    if json_out:
        print(json.dumps([{"problem": str(r.problem), "length": r.length, "status": r.status,
                           "seconds": r.seconds, "cached": r.cached, "error": r.error} for r in results]))
    timeouts = [r for r in results if r.status == "timeout"]
    errors = [r for r in results if r.status == "error"]
    if not json_out:
        solved = sum(r.status == "optimal" for r in results)
        print(f"{solved} of {len(results)} problems solved optimally"
              + (f", {len(timeouts)} out of time ({time_limit:g} s)" if timeouts else "")
              + (f", {len(errors)} failed" if errors else ""))
    if errors:
        raise fail(f"{len(errors)} problems could not be solved: {errors[0].problem}: {errors[0].error}", 1)


def compute(paths: list[Path], time_limit: float, domain: Path | None = None, quiet: bool = False):
    """Used by ``qplan bench --optimal`` too: one line per problem as it is done."""
    from qplan.domains.load import find_domain, problem_files
    from qplan.domains.optimal import optimal_lengths

    # Other worlds know their optimal lengths themselves (a plugin's world, the cooking tasks).
    files = [Path(p) for p in problem_files(list(paths)) if str(p).endswith(".pddl")]
    pairs = [(f, Path(domain) if domain else find_domain(f)) for f in files]

    def say(found) -> None:
        if quiet:
            return
        what = {"optimal": f"optimal length {found.length}", "timeout": f"no plan within {found.time_limit_s:g} s",
                "unsolvable": "unsolvable", "error": f"failed: {found.error}"}[found.status]
        print(f"{found.problem}: {what}" + (" (cached)" if found.cached else f" ({found.seconds:.1f} s)"),
              flush=True)

    return optimal_lengths(pairs, time_limit, on_done=say)
