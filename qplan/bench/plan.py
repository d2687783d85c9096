"""What a bench asks for: its configuration, and the runs it stands for, in a fixed order.

Bad input (an unknown planner or option, a planner that cannot run a problem, a malformed
problem file) fails in ``plan_runs``, before any folder is made or any run starts.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

from pydantic import ConfigDict, Field

from qplan.bench.keys import problem_id, run_key
from qplan.core.errors import UsageError
from qplan.core.settings import RunSettings
from qplan.planners import registry


@dataclass(frozen=True)
class RunSpec:
    problem_path: str
    domain_path: str | None
    planner: str
    model: str | None
    seed: int
    problem_id: str = ""  # digest of the problem and domain files (see qplan.bench.keys)
    domain: str = ""  # the problem's domain name, for file names and progress lines

    @property
    def key(self) -> str:
        return run_key(self.planner, self.model, self.seed, self.problem_id or self.problem_path)

    @property
    def threaded(self) -> bool:
        """A run that mostly waits on a model: a thread suffices (or a fraction of a CPU)."""
        return registry.spec(self.planner).needs_model

    def trace_name(self) -> str:
        digest = hashlib.sha256(self.key.encode()).hexdigest()[:10]
        stem = Path(self.problem_path).stem
        domain = f"{self.domain}-" if self.domain else ""
        return f"{self.planner.replace(':', '_')}-{domain}{stem}-s{self.seed}-{digest}.json"

    @property
    def label(self) -> str:
        """The run as a person reads it: planner, seed, domain and problem."""
        where = f"{self.domain} {Path(self.problem_path).name}" if self.domain else self.problem_path
        return f"{self.planner} s{self.seed} {where}"


class BenchConfig(RunSettings):
    """A bench: the grid (problems x planners x models x seeds), where it is written, where
    it runs, and the settings every run shares (the ``RunSettings`` fields)."""

    model_config = ConfigDict(extra="forbid", arbitrary_types_allowed=True)

    problems: list[str]
    planners: list[str]
    out: Path
    model: str | None = None  # comma-separated: a grid dimension
    seeds: list[int] = Field(default_factory=lambda: [0])
    jobs: int = 0  # runs at once; 0: the executor chooses (1 locally, twice the CPUs on Ray)
    max_cost: float | None = None
    api_key: str | None = Field(default=None, repr=False)  # passed to the runs, never written to run.json
    domain: str | None = None
    command: list[str] = Field(default_factory=list)
    retry_errors: bool = True  # rerun runs whose last row is an infrastructure error
    # Where runs execute (qplan.bench.executors).
    executor: str = "local"
    ray_address: str | None = None
    ray_runtime_env: dict | None = None
    ray_connect_timeout_s: float = 60.0
    retries: int = 3  # Ray's retries of a run whose worker died
    # Per-provider model-call limits across all workers (qplan.llm.rate_limits).
    concurrency: int | None = None
    rpm: int | None = None
    tpm: int | None = None

    def models(self) -> list[str]:
        return list(dict.fromkeys(m.strip() for m in (self.model or "").split(",") if m.strip()))


def plan_runs(config: BenchConfig) -> list[RunSpec]:
    """The runs a bench asks for, in a fixed order; bad input fails here, before any run."""
    from qplan.bench.run import check_action_order
    from qplan.domains.load import load_problem, problem_files

    specs = list({s.name: s for s in (registry.spec(name) for name in config.planners)}.values())
    if not specs:
        raise UsageError("no planner given: pass --planner A,B,...")
    known = set().union(*(s.option_fields() for s in specs))
    unknown = sorted(set(config.planner_options) - known)
    if unknown:
        raise UsageError(f"unknown option {unknown[0]!r}: no planner of this bench has it; valid: "
                         f"{', '.join(sorted(known)) or 'none (they take no options)'}")
    planners = {s.name: s.create(planner_options_for(s, config.planner_options)) for s in specs}
    needing = [p.name for p in planners.values() if p.needs_model]
    models = config.models()
    if needing and not models:
        raise UsageError(f"{', '.join(needing)} need a model: pass --model (local/gemma3-270m works offline)")
    check_action_order(config.action_order, config.model)
    runs = []
    seen: set[str] = set()
    for path in problem_files(config.problems):
        loaded = load_problem(path, Path(config.domain) if config.domain and path.suffix == ".pddl" else None,
                              config.world)
        domain = loaded.domain_path  # malformed input is reported now, with its file name
        for spec in specs:
            planner = planners[spec.name]
            reason = planner.cannot_run(loaded.kind, models[0] if models else None, str(path))
            if reason:
                raise UsageError(reason)
            for model in models if planner.needs_model else [None]:  # --model A,B is a grid dimension
                for seed in dict.fromkeys(config.seeds):
                    run = RunSpec(str(path), str(domain) if domain else None, spec.name, model, seed,
                                  problem_id(path, domain), loaded.domain_name)
                    if run.key not in seen:  # the same problem named twice is one run
                        seen.add(run.key)
                        runs.append(run)
    return runs


def planner_options_for(spec: registry.PlannerSpec, options: dict[str, object]) -> dict[str, object]:
    """The ``-o`` options one planner of a bench takes: a bench's options go to every planner
    that has them (plan_runs refuses a key that no planner of the bench has)."""
    own = spec.option_fields()
    return {k: v for k, v in options.items() if k in own}
