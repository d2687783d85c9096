"""Limits on reading a problem: grounding and translation stop at a deadline or a memory cap.

A problem file can be far too big to ground (a Blocksworld problem with 200,000 blocks has
4·10^10 stack actions). Loading it must not hang or exhaust the machine: grounding checks the
clock and the process's resident memory as it goes, the translator runs with a timeout and an
address-space limit, and either says in one line which limit it hit.

The deadline is the run's ``--deadline``; the memory cap is ``QPLAN_MEMORY_MB`` (default: half
of the machine's memory).
"""

from __future__ import annotations

import contextlib
import contextvars
import os
import time
from collections.abc import Iterator
from dataclasses import dataclass

from qplan.core.errors import PDDLError

MEMORY_ENV = "QPLAN_MEMORY_MB"


class LoadLimitError(PDDLError):
    """Grounding or translating a problem passed the deadline or the memory cap."""


def default_memory_mb() -> int:
    raw = os.environ.get(MEMORY_ENV)
    if raw:
        try:
            value = int(raw)
        except ValueError:
            raise PDDLError(f"{MEMORY_ENV} must be a whole number of megabytes, not {raw!r}") from None
        if value <= 0:
            raise PDDLError(f"{MEMORY_ENV} must be positive, not {value}")
        return value
    try:
        total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return 8192
    return max(512, total // 2 // 2**20)


def resident_mb() -> float:
    """This process's resident memory in MB (0 where it cannot be read)."""
    try:
        with open("/proc/self/statm", encoding="ascii") as handle:
            pages = int(handle.read().split()[1])
        return pages * os.sysconf("SC_PAGE_SIZE") / 2**20
    except (OSError, ValueError, IndexError):
        return 0.0


@dataclass(frozen=True)
class LoadLimits:
    deadline_s: float | None = None  # seconds from the start of loading one problem
    memory_mb: int | None = None  # None: default_memory_mb()

    def start(self) -> Clock:
        memory = self.memory_mb if self.memory_mb is not None else default_memory_mb()
        ends = None if self.deadline_s is None else time.monotonic() + self.deadline_s
        return Clock(self.deadline_s, ends, memory)


@dataclass(frozen=True)
class Clock:
    """The limits of one problem being loaded, started when loading starts."""

    deadline_s: float | None
    ends: float | None  # time.monotonic()
    memory_mb: int

    def left_s(self) -> float | None:
        return None if self.ends is None else max(0.0, self.ends - time.monotonic())

    def check(self, what: str, progress: str = "") -> None:
        """Raise LoadLimitError when the deadline has passed or memory is over the cap."""
        done = f" ({progress})" if progress else ""
        if self.ends is not None and time.monotonic() > self.ends:
            raise LoadLimitError(f"{what} stopped at the --deadline of {self.deadline_s:g} s{done}; "
                                 "the problem is too big to ground in that time")
        used = resident_mb()
        if used > self.memory_mb:
            raise LoadLimitError(f"{what} stopped at the memory limit of {self.memory_mb} MB{done}; "
                                 f"the problem is too big to ground (set {MEMORY_ENV} to allow more)")


_current: contextvars.ContextVar[LoadLimits | None] = contextvars.ContextVar("qplan_load_limits", default=None)


def current() -> LoadLimits:
    """The limits loading uses when none are given: set by ``limits`` (the CLI's --deadline)."""
    return _current.get() or LoadLimits()


def use(deadline_s: float | None = None, memory_mb: int | None = None) -> LoadLimits:
    """Load problems under these limits from now on in this context: a command's --deadline.
    (The CLI runs each command in a context of its own, so they end with the command.)"""
    chosen = LoadLimits(deadline_s, memory_mb)
    _current.set(chosen)
    return chosen


@contextlib.contextmanager
def limits(deadline_s: float | None = None, memory_mb: int | None = None) -> Iterator[LoadLimits]:
    """Load problems under these limits inside the block (this thread and context only)."""
    chosen = LoadLimits(deadline_s, memory_mb)
    token = _current.set(chosen)
    try:
        yield chosen
    finally:
        _current.reset(token)
