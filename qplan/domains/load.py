"""Finding the domain of a problem, its optimal length, and loading it as a world model."""

from __future__ import annotations

import json
from pathlib import Path

from qplan.core.errors import InputFileError, PDDLError
from qplan.core.problem import LoadedProblem
from qplan.core.urls import ServedProblem, served_url
from qplan.domains.backends import open_pddl_world
from qplan.domains.bounds import LoadLimits

META_FILE = "meta.json"


def find_domain(problem: Path) -> Path:
    """``domain.pddl`` in the problem's folder, else in its parent."""
    for folder in (problem.parent, problem.parent.parent):
        candidate = folder / "domain.pddl"
        if candidate.is_file() and candidate.resolve() != problem.resolve():
            return candidate
    raise InputFileError(f"no domain.pddl next to {problem} or in its parent folder; pass --domain")


def problem_key(problem: Path) -> str:
    return f"{problem.parent.name}/{problem.name}"


def known_optimal_length(problem: Path) -> int | None:
    """From a qplan ``meta.json`` beside the problem, or a PlanBench optimal-plans file above it."""
    meta = problem.parent / META_FILE
    if meta.is_file():
        entry = _read_json(meta).get("problems", {}).get(problem.name)
        if entry and entry.get("optimal_length") is not None:
            return int(entry["optimal_length"])
    planbench = problem.parent.parent / f"optimal_plans_{problem.parent.name}.json"
    if planbench.is_file():
        entry = _read_json(planbench).get(problem.name)
        if entry and "length" in entry:
            return int(entry["length"])
    return _computed_optimal_length(problem)


def _computed_optimal_length(problem: Path) -> int | None:
    """What ``qplan optimal`` found for this exact problem text (its sidecar file)."""
    from qplan.domains.optimal import SIDECAR, cached_length

    if not (problem.parent / SIDECAR).is_file():
        return None
    try:
        return cached_length(problem, find_domain(problem))
    except InputFileError:
        return None


# path -> (the file's bytes, what they parse to): a bench or replay loads many problems that
# share one lengths file; it is read every time (an edit is seen) but parsed only when it changed.
_parsed_json: dict[str, tuple[bytes, dict]] = {}


def _read_json(path: Path) -> dict:
    """The file's JSON object (read-only: the parse is shared between callers)."""
    try:
        raw = path.read_bytes()
        known = _parsed_json.get(str(path))
        if known is not None and known[0] == raw:
            return known[1]
        data = json.loads(raw.decode("utf-8"))
    except (OSError, ValueError) as exc:
        raise InputFileError(f"cannot read {path}: {exc}") from exc
    data = data if isinstance(data, dict) else {}
    if len(_parsed_json) >= 32:
        _parsed_json.clear()
    _parsed_json[str(path)] = (raw, data)
    return data


def load_problem(problem: str | Path, domain: str | Path | None = None, world: str = "auto",
                 limits: LoadLimits | None = None) -> LoadedProblem:
    url = served_url(problem)
    if url is not None:
        return load_served(url)
    problem_path = Path(problem)
    if not problem_path.exists() and problem_path.with_suffix(".json").is_file():
        problem_path = problem_path.with_suffix(".json")  # domains/cooking/base_cook
    if problem_path.suffix == ".json" and problem_path.is_file():
        return _load_cooking(problem_path)
    if problem_path.is_dir():
        raise InputFileError(f"{problem_path} is a folder; name one problem file (qplan bench takes folders)")
    if problem_path.suffix.lower() != ".pddl" or not problem_path.is_file():
        plugged = _load_plugin(str(problem), problem_path)  # a plugin's file or URI
        if plugged is not None:
            return plugged
    if not problem_path.is_file():
        raise InputFileError(f"problem file not found: {problem_path}")
    if _is_domain_file(problem_path) and (problem_path.name == "domain.pddl" or not domain):
        raise InputFileError(f"{problem_path} is a domain file, not a problem; name a problem file "
                             "(its domain is found beside it, or given with --domain)")
    domain_path = Path(domain) if domain else find_domain(problem_path)
    world_model = open_pddl_world(domain_path, problem_path, world, limits)
    return LoadedProblem(
        world=world_model,
        key=problem_key(problem_path),
        domain_name=world_model.name,
        problem_path=problem_path,
        domain_path=domain_path,
        optimal_length=known_optimal_length(problem_path),
        backend=world_model.backend,
    )


def _load_cooking(path: Path) -> LoadedProblem:
    from qplan.domains.cooking.tasks import is_cooking_file, load_task

    if not is_cooking_file(path):
        raise InputFileError(f"{path} is not a cooking task (a JSON file with \"kind\": \"cooking\")")
    world, data = load_task(path)
    optimal = data.get("optimal_length")
    return LoadedProblem(world=world, key=problem_key(path), domain_name="cooking", problem_path=path,
                         domain_path=None, optimal_length=int(optimal) if optimal is not None else None,
                         kind="cooking", backend="cooking")


def problem_files(paths: list[str | Path]) -> list[Path]:
    """Problem files named directly or found in folders (sorted; domain files left out):
    PDDL problems, cooking tasks and the files of world plugins; served worlds' URLs and
    plugins' URIs pass through as named."""
    from qplan.domains.cooking.tasks import is_cooking_file
    from qplan.domains.plugins import claims

    found: list[Path] = []
    for raw in paths:
        url = served_url(raw)
        if url is not None:
            found.append(ServedProblem(url))  # type: ignore[arg-type]  (a str that answers as a path)
            continue
        path = Path(raw)
        if path.is_dir():
            found.extend(sorted(p for p in path.rglob("*") if (p.suffix == ".pddl" and not _is_domain_file(p))
                                or is_cooking_file(p) or claims(p)))
        elif path.is_file():
            found.append(path)
        elif _is_uri(str(raw)):
            found.append(ServedProblem(str(raw)))  # type: ignore[arg-type]  (a plugin opens it)
        else:
            raise InputFileError(f"no such file or folder: {path}")
    if not found:
        raise PDDLError(f"no PDDL problems found in {', '.join(map(str, paths))}")
    return found


def _is_uri(text: str) -> bool:
    """``scheme:rest`` with a scheme of two letters or more (``C:`` drive letters are not one)."""
    scheme, sep, rest = text.partition(":")
    return bool(sep and rest and len(scheme) > 1 and scheme.replace("-", "").replace("+", "").isalnum())


def _load_plugin(problem: str, path: Path) -> LoadedProblem | None:
    from qplan.domains.plugins import open_plugin_world

    opened = open_plugin_world(str(path) if path.exists() else problem)
    if opened is None:
        return None
    plugin, world_model = opened
    optimal = getattr(world_model, "optimal_length", None)
    if not isinstance(optimal, int) and path.is_file():
        optimal = known_optimal_length(path)  # a meta.json beside the files, as for shipped sets
    key = problem_key(path) if path.is_file() else problem
    return LoadedProblem(world=world_model, key=key, domain_name=world_model.name,
                         problem_path=path if path.is_file() else ServedProblem(problem),  # type: ignore[arg-type]
                         domain_path=None, optimal_length=int(optimal) if isinstance(optimal, int) else None,
                         kind="world", backend=plugin.name)


def load_served(url: str) -> LoadedProblem:
    """A problem whose world model answers at ``url`` (``qplan serve-world``)."""
    from qplan.domains.served import ServedWorld

    world_model = ServedWorld(url)
    info = world_model.info
    optimal = info.get("optimal_length")
    return LoadedProblem(world=world_model, key=str(info.get("key") or url),
                         domain_name=str(info.get("domain_name") or world_model.name),
                         problem_path=ServedProblem(url),  # type: ignore[arg-type]  (keeps its two slashes)
                         domain_path=None, optimal_length=int(optimal) if isinstance(optimal, int) else None,
                         kind="world", backend="served")


def _is_domain_file(path: Path) -> bool:
    if path.name == "domain.pddl":
        return True
    if path.is_symlink() and not path.exists():
        raise InputFileError(f"{path} is a symbolic link that leads to no file (dangling, or a loop)")
    try:
        with path.open(encoding="utf-8", errors="replace") as handle:
            head = handle.read(400).lower()
    except OSError as exc:
        raise InputFileError(f"cannot read {path}: {exc.strerror}") from None
    return "(domain" in head and "(problem" not in head
