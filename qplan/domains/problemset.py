"""Seeded problem sets: problems, a copy of the domain, and a ``meta.json`` sidecar
holding each problem's optimal plan (Fast Downward A* with LM-cut)."""

from __future__ import annotations

import importlib
import json
import random
import shutil
from collections.abc import Callable
from pathlib import Path

import qplan
from qplan.core.errors import InputFileError, UnknownDomainError, UsageError
from qplan.data import shipped_domains
from qplan.domains.load import META_FILE

SHIPPED_DIR = shipped_domains()
GENERATORS = {
    "blocksworld": "qplan.domains.generators.blocksworld",
    "gripper": "qplan.domains.generators.gripper",
    "grippers": "qplan.domains.generators.grippers",
    "logistics": "qplan.domains.generators.logistics",
}
MAX_ATTEMPTS = 200


def shipped_domain_file(domain: str) -> Path:
    path = SHIPPED_DIR / domain / "domain.pddl"
    if not path.is_file():
        raise InputFileError(f"the shipped domain file {path} is missing (reinstall qplan)")
    return path


def clear_problem_folder(out: str | Path, force: bool) -> None:
    """Refuse to write a set over an older one, or with ``force`` remove the older one's
    problems, domain copy and meta.json (nothing else in the folder is touched)."""
    folder = Path(out)
    if not folder.is_dir():
        return
    old = [p for p in folder.iterdir() if p.is_file() and (p.suffix in (".pddl", ".json"))]
    if not old:
        return
    if not force:
        raise UsageError(f"{folder} already holds {_what(old)}; choose an empty folder or pass "
                         "--force to replace them")
    for path in old:
        path.unlink()


def _what(files: list[Path]) -> str:
    """The older set's files in words: "5 problems, a domain file and meta.json"."""
    problems = sum(1 for p in files if p.name not in ("domain.pddl", "meta.json"))
    parts = [f"{problems} problem{'s' if problems != 1 else ''}"] if problems else []
    if any(p.name == "domain.pddl" for p in files):
        parts.append("a domain file")
    if any(p.name == "meta.json" for p in files):
        parts.append("meta.json")
    return parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " and " + parts[-1]


def generator(domain: str):
    if domain not in GENERATORS:
        raise UnknownDomainError(f"no generator for domain {domain!r}; choose from {', '.join(GENERATORS)}, cooking")
    return importlib.import_module(GENERATORS[domain])


def generate_set(domain: str, count: int, seed: int, out: str | Path, min_length: int = 4,
                 max_length: int = 20, progress: Callable[[int, int], None] | None = None) -> dict:
    """Write ``count`` solvable problems whose optimal length lies in [min_length, max_length].

    Problem i depends only on (domain, seed, i), so a larger count extends a smaller set.
    """
    from qplan.core.fastdownward import run_fd

    module = generator(domain)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    source = shipped_domain_file(domain)
    domain_file = out.parent / "domain.pddl"
    # Beside the shipped domain file (domains/<d>/problems) no copy is needed.
    if not domain_file.is_file() or domain_file.read_bytes() != source.read_bytes():
        domain_file = out / "domain.pddl"
        shutil.copyfile(source, domain_file)
    entries: dict[str, dict] = {}
    seen: set[str] = set()
    for index in range(1, count + 1):
        filename = f"p{index:03d}.pddl"
        for attempt in range(MAX_ATTEMPTS):
            rng = random.Random(f"{domain}:{seed}:{index}:{attempt}")
            candidate = module.generate(rng, index)
            body = candidate.pddl.split("\n", 1)[1]  # the same problem under another name is a repeat
            if body in seen:
                continue
            path = out / filename
            path.write_text(candidate.pddl)
            result = run_fd(domain_file, path, "astar", "lmcut")
            if result.solved and min_length <= len(result.plan) <= max_length:
                seen.add(body)
                entries[filename] = {
                    "name": candidate.name,
                    "optimal_length": len(result.plan),
                    "optimal_plan": result.plan,
                    "params": candidate.params,
                    "attempt": attempt,
                }
                break
        else:
            raise InputFileError(f"could not generate problem {index} of {domain} within {MAX_ATTEMPTS} attempts")
        if progress:
            progress(index, count)
    meta = {
        "domain": domain,
        "seed": seed,
        "count": count,
        "optimal_length_range": [min_length, max_length],
        "optimal_planner": "fast-downward astar(lmcut())",
        "generator": f"qplan {qplan.__version__}",
        "problems": entries,
    }
    (out / META_FILE).write_text(json.dumps(meta, indent=1, sort_keys=False) + "\n")
    return meta
