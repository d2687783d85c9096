"""Immutable cooking states and the objects they talk about.

A state is a value: where the robot is, what it holds, the stack of items on each station
(bottom first), each started cooking timer (item -> (stove, steps)), and each item's cut
count. Everything is kept in sorted tuples so equal states hash equally.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import cache

STATION_TYPES = ("table", "stove", "board", "fryer", "sink")
ITEM_TYPES = ("topbun", "bottombun", "bread", "lettuce", "onion", "tomato", "patty", "chicken", "cheese", "potato")
COOKABLE = ("patty", "chicken")
CUTTABLE = ("lettuce", "onion", "tomato")
COOK_STEPS = 4  # the cook step itself and three more
CUTS = 3
READABLE = {"topbun": "top bun", "bottombun": "bottom bun"}
_SAME = object()  # a field left as it is (None is a value: an empty hand)


@cache
def kind(name: str) -> str:
    """``patty2`` -> ``patty``."""
    match = re.fullmatch(r"([a-z]+?)(\d+)", name)
    if not match:
        raise ValueError(f"object name {name!r} is not a type followed by a number")
    return match.group(1)


def readable(kind_name: str) -> str:
    return READABLE.get(kind_name, kind_name)


@dataclass(frozen=True)
class CookingState:
    robot: str
    at: str
    holding: str | None
    stacks: tuple[tuple[str, tuple[str, ...]], ...]  # (station, items bottom -> top), every station listed
    timers: tuple[tuple[str, str, int], ...] = ()  # (item, stove, steps so far)
    cuts: tuple[tuple[str, int], ...] = ()

    # -- reading -------------------------------------------------------------
    def stack(self, station: str) -> tuple[str, ...]:
        for name, items in self.stacks:
            if name == station:
                return items
        raise KeyError(station)

    def station_of(self, item: str) -> str | None:
        for name, items in self.stacks:
            if item in items:
                return name
        return None

    def below(self, item: str) -> str | None:
        station = self.station_of(item)
        if station is None:
            return None
        items = self.stack(station)
        index = items.index(item)
        return items[index - 1] if index > 0 else None

    def clear(self, item: str) -> bool:
        station = self.station_of(item)
        return station is not None and self.stack(station)[-1] == item

    def timer(self, item: str) -> tuple[str, int] | None:
        for name, stove, steps in self.timers:
            if name == item:
                return stove, steps
        return None

    def cooked(self, item: str) -> bool:
        found = self.timer(item)
        return found is not None and found[1] >= COOK_STEPS

    def cooking(self, item: str) -> bool:
        found = self.timer(item)
        return found is not None and found[1] < COOK_STEPS

    def cut_count(self, item: str) -> int:
        return dict(self.cuts).get(item, 0)

    def is_cut(self, item: str) -> bool:
        return self.cut_count(item) >= CUTS

    def items(self) -> list[str]:
        found = [i for _, items in self.stacks for i in items]
        return sorted(found + ([self.holding] if self.holding else []))

    # -- changing (each returns a new state) -------------------------------------
    def but(self, *, at=_SAME, holding=_SAME, stacks=_SAME, timers=_SAME) -> CookingState:
        """This state with the named fields changed: ``dataclasses.replace`` without its per-call
        look at the fields, which the cooking search pays millions of times."""
        return CookingState(self.robot, self.at if at is _SAME else at, self.holding if holding is _SAME else holding,
                            self.stacks if stacks is _SAME else stacks, self.timers if timers is _SAME else timers,
                            self.cuts)

    def with_stack(self, station: str, items: tuple[str, ...], holding=_SAME) -> CookingState:
        return self.but(stacks=tuple((s, items if s == station else old) for s, old in self.stacks), holding=holding)

    def with_timer(self, item: str, stove: str, steps: int) -> CookingState:
        others = tuple(t for t in self.timers if t[0] != item)
        return self.but(timers=tuple(sorted(others + ((item, stove, steps),))))

    def with_cut(self, item: str) -> CookingState:
        counts = dict(self.cuts)
        counts[item] = counts.get(item, 0) + 1
        return CookingState(self.robot, self.at, self.holding, self.stacks, self.timers, tuple(sorted(counts.items())))

    def tick(self) -> CookingState:
        """Advance every running timer whose item sits directly on its stove."""
        if not self.timers:
            return self  # nothing cooks: the same value
        timers = []
        for item, stove, steps in self.timers:
            running = steps < COOK_STEPS and self.stack(stove)[:1] == (item,)
            timers.append((item, stove, steps + 1 if running else steps))
        return self.but(timers=tuple(timers))
