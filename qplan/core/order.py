"""Order sources: in which order a planner is offered a state's actions.

A planner that takes several actions from a state without asking the model (ToI's skip rule)
executes them in the order it is offered them, and that order decides which child is rated,
pushed or kept first. qplan sorts them by default, so runs are reproducible. The paper's code
used a Python set's iteration order, which depends on string hashing and is not
reproducible; to replay its recorded runs, a run can be given the orders the recording shows.

The order is something a run is given (``RunOptions.action_order`` -> ``PlanningTask``);
planners never learn where it came from.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence


class ActionOrder:
    """Sorted order, the default."""

    name = "sorted"

    def arrange(self, actions: Sequence[str]) -> list[str]:
        return sorted(actions)


class RecordedOrder(ActionOrder):
    """Orders seen in a recording, looked up by the set of actions being offered.

    Within one recorded run a given set of actions always came out in one order (a set's
    iteration order is fixed by its members' hashes in one process), so the set is the key.
    A set the recording never offered falls back to sorted order; ``misses`` counts those.
    """

    name = "recorded"

    def __init__(self, orders: Iterable[Sequence[str]]):
        self._table: dict[frozenset[str], list[str]] = {}
        for order in orders:
            self._table.setdefault(frozenset(order), list(order))
        self.hits = 0
        self.misses = 0

    def __len__(self) -> int:
        return len(self._table)

    def arrange(self, actions: Sequence[str]) -> list[str]:
        recorded = self._table.get(frozenset(actions))
        if recorded is None or len(recorded) != len(actions):
            self.misses += len(actions) > 1
            return sorted(actions)
        self.hits += 1
        return list(recorded)
