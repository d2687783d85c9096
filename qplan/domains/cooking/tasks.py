"""Cooking task files (JSON), their loading, and seeded variants.

A task file holds ``"kind": "cooking"``, the stations, the items on each (bottom first), where
the robot starts, items that start cooked, the goal as facts over typed placeholders
(``["atop", "topbun#1", "patty#1"]``), the task text for the model, and, for generated
problems, the optimal length and one optimal plan.
"""

from __future__ import annotations

import json
import random
from pathlib import Path

from qplan.core.errors import InputFileError
from qplan.data import shipped_domains
from qplan.domains.cooking.state import ITEM_TYPES, STATION_TYPES, kind
from qplan.domains.cooking.world import CookingTask, CookingWorld, Fact

FAMILIES = ("base_cook", "base_cut", "cook_patties", "cut_lettuces", "cook_then_cut", "cut_then_cook",
            "lettuce_only_burger", "cheese_burger", "assemble_one_by_one", "assemble_parallel")
SHORTEST = {"base_cook": 4, "base_cut": 3, "cook_patties": 12, "cut_lettuces": 13, "cook_then_cut": 11,
            "cut_then_cook": 11, "lettuce_only_burger": 14, "cheese_burger": 18, "assemble_one_by_one": 15,
            "assemble_parallel": 15}
FAMILY_DIR = shipped_domains() / "cooking"
TABLE_ONLY_DISTRACTORS = ("cheese_burger",)


def is_cooking_file(path: Path) -> bool:
    if path.suffix != ".json" or path.name == "meta.json":
        return False
    try:
        return json.loads(path.read_text()).get("kind") == "cooking"
    except (OSError, ValueError, AttributeError):
        return False


def task_from_dict(data: dict, name: str) -> CookingTask:
    try:
        stations = [str(s) for s in data["stations"]]
        items = {str(s): [str(i) for i in v] for s, v in data.get("items", {}).items()}
        goal = [Fact(str(f[0]), tuple(str(a) for a in f[1:])) for f in data["goal"]]
        task = CookingTask(name=name, family=str(data.get("family", name)), text=str(data.get("text", "")),
                           stations=stations, items=items, robot_at=str(data["robot_at"]), goal=goal,
                           goal_text=str(data.get("goal_text", "")), cooked=[str(c) for c in data.get("cooked", [])],
                           robot=str(data.get("robot", "robot1")))
    except (KeyError, TypeError, IndexError) as exc:
        raise InputFileError(f"{name}: not a cooking task ({exc})") from None
    _check(task)
    return task


def _check(task: CookingTask) -> None:
    for station in task.stations:
        if kind(station) not in STATION_TYPES:
            raise InputFileError(f"{task.name}: unknown station type in {station!r}")
    for station, items in task.items.items():
        if station not in task.stations:
            raise InputFileError(f"{task.name}: items on unknown station {station!r}")
        for item in items:
            if kind(item) not in ITEM_TYPES:
                raise InputFileError(f"{task.name}: unknown item type in {item!r}")
    if task.robot_at not in task.stations:
        raise InputFileError(f"{task.name}: the robot starts at unknown station {task.robot_at!r}")
    for fact in task.goal:
        if fact.predicate not in ("cooked", "cut", "atop", "on"):
            raise InputFileError(f"{task.name}: unknown goal fact {fact.predicate!r}")


def load_task(path: str | Path) -> tuple[CookingWorld, dict]:
    p = Path(path)
    try:
        data = json.loads(p.read_text())
    except (OSError, ValueError) as exc:
        raise InputFileError(f"cannot read cooking task {p}: {exc}") from None
    return CookingWorld(task_from_dict(data, p.stem)), data


def family_data(family: str) -> dict:
    path = FAMILY_DIR / f"{family}.json"
    if not path.is_file():
        raise InputFileError(f"the cooking family file {path} is missing")
    return json.loads(path.read_text())


# -- seeded variants ------------------------------------------------------------------

def variant(family: str, seed: int) -> dict:
    """The family's layout with distractor stations and items added and objects renamed.

    Each object type is renumbered by a seeded shuffle, one or two distractor stations (tables,
    boards, stoves) are added, and one or two distractor items are put on empty stations (some
    may help: a distractor patty on a stove shortens the optimum, as in the original).
    """
    rng = random.Random(f"cooking:{family}:{seed}")
    data = json.loads(json.dumps(family_data(family)))
    stations = list(data["stations"])
    for _ in range(rng.randint(1, 2)):
        stations.append(_fresh(rng.choice(["table", "table", "board", "stove"]), stations))
    items = {s: list(v) for s, v in data.get("items", {}).items()}
    empty = [s for s in stations if not items.get(s) and s != data["robot_at"]]
    if family in TABLE_ONLY_DISTRACTORS:
        # Distractors on its stove or board would multiply the cheeseburger's search space
        # (the optimum is searched for exactly); it keeps them on tables.
        empty = [s for s in empty if kind(s) == "table"]
    rng.shuffle(empty)
    present = [i for v in items.values() for i in v]
    for _ in range(rng.randint(1, 2)):
        if not empty:
            break
        item_type = rng.choice(["onion", "tomato", "cheese", "bread", "potato", "lettuce", "patty", "chicken"])
        items[empty.pop()] = [_fresh(item_type, present)]
        present = [i for v in items.values() for i in v]
    data["stations"], data["items"] = stations, items
    return _rename(data, rng) | {"seed": seed, "family": family}


def _fresh(prefix: str, existing: list[str]) -> str:
    n = 1
    while f"{prefix}{n}" in existing:
        n += 1
    return f"{prefix}{n}"


def _rename(data: dict, rng: random.Random) -> dict:
    names = set(data["stations"]) | {i for v in data["items"].values() for i in v}
    by_type: dict[str, list[str]] = {}
    for name in sorted(names, key=lambda n: (kind(n), int(n[len(kind(n)):]))):
        by_type.setdefault(kind(name), []).append(name)
    mapping: dict[str, str] = {}
    for type_name, members in by_type.items():
        numbers = list(range(1, len(members) + 1))
        rng.shuffle(numbers)
        mapping.update({m: f"{type_name}{n}" for m, n in zip(members, numbers, strict=True)})
    out = dict(data)
    out["stations"] = sorted((mapping[s] for s in data["stations"]), key=lambda n: (kind(n), int(n[len(kind(n)):])))
    out["items"] = {mapping[s]: [mapping[i] for i in v] for s, v in data["items"].items()}
    out["robot_at"] = mapping[data["robot_at"]]
    out["cooked"] = [mapping[c] for c in data.get("cooked", [])]
    return out


def generate_cooking(count: int, seed: int, out: str | Path, progress=None) -> dict:
    """``count`` problems: problem i is family i % 10 with seed ``seed + i // 10``; each gets
    its optimal length and one optimal plan, found by search over the simulator."""
    from qplan.domains.cooking.search import optimal_plan

    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    entries = {}
    for index in range(count):
        family = FAMILIES[index % len(FAMILIES)]
        problem_seed = seed + index // len(FAMILIES)
        data = variant(family, problem_seed)
        name = f"{family}-s{problem_seed}.json"
        world = CookingWorld(task_from_dict(data, name))
        plan = optimal_plan(world)
        if plan is None:
            raise InputFileError(f"cooking variant {name} has no plan")
        data["optimal_length"] = len(plan)
        data["optimal_plan"] = plan
        (folder / name).write_text(json.dumps(data, indent=1) + "\n")
        entries[name] = {"family": family, "seed": problem_seed, "optimal_length": len(plan)}
        if progress:
            progress(index + 1, count)
    meta = {"domain": "cooking", "seed": seed, "count": count, "optimal_planner": "A* search (admissible heuristic)",
            "problems": entries}
    (folder / "meta.json").write_text(json.dumps(meta, indent=1) + "\n")
    return meta
