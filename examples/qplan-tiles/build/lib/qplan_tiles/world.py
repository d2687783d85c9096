"""The sliding-tile puzzle as a qplan world model (not PDDL: plain Python).

A state is a tuple of the board's cells row by row, 0 standing for the blank. The action
``slide(t5,up)`` moves tile 5 up into the blank above it. Problems come from ``.tiles`` files
(JSON: ``{"size": 3, "start": [[...], ...]}``) or from URIs such as ``tiles:3x3/seed=7/moves=8``
(the solved board scrambled by 8 random slides).
"""

from __future__ import annotations

import json
import random
import re
from pathlib import Path

from qplan.core.errors import ActionSyntaxError, InvalidAction, UsageError

MOVES = {"up": (-1, 0), "down": (1, 0), "left": (0, -1), "right": (0, 1)}
_ACTION = re.compile(r"slide\s*\(\s*t(\d+)\s*,\s*(up|down|left|right)\s*\)", re.I)
_URI = re.compile(r"^tiles:(\d+)x\1(?:/seed=(\d+))?(?:/moves=(\d+))?$")


class TilesWorld:
    name = "tiles"
    style = "generic"

    def __init__(self, size: int, start: tuple[int, ...]):
        if sorted(start) != list(range(size * size)):
            raise UsageError(f"a {size}x{size} board holds the numbers 0..{size * size - 1} once each")
        self.size = size
        self.start = tuple(start)
        self.goal = tuple(list(range(1, size * size)) + [0])

    # -- the world-model protocol ---------------------------------------------------------
    def initial_state(self) -> tuple[int, ...]:
        return self.start

    def is_goal(self, state) -> bool:
        return state == self.goal

    def valid_actions(self, state) -> list[str]:
        row, col = divmod(state.index(0), self.size)
        out = []
        for direction, (dr, dc) in MOVES.items():
            # The tile that slides in `direction` sits on the other side of the blank.
            r, c = row - dr, col - dc
            if 0 <= r < self.size and 0 <= c < self.size:
                out.append(f"slide(t{state[r * self.size + c]},{direction})")
        return sorted(out)

    def step(self, state, action: str):
        if action not in self.valid_actions(state):
            raise InvalidAction(f"{action} is not possible: tile {action[7:].split(',')[0]} is not next to the "
                                "blank on that side")
        tile, direction = _ACTION.fullmatch(action).groups()
        cells = list(state)
        here, blank = cells.index(int(tile)), cells.index(0)
        cells[here], cells[blank] = 0, int(tile)
        return tuple(cells)

    def parse_action(self, text: str) -> str:
        found = _ACTION.fullmatch(text.strip())
        if not found:
            raise ActionSyntaxError(f"cannot read {text.strip()!r} as slide(tN,up|down|left|right)")
        return f"slide(t{int(found.group(1))},{found.group(2).lower()})"

    def find_actions(self, text: str) -> list[str]:
        return [f"slide(t{int(t)},{d.lower()})" for t, d in _ACTION.findall(text)]

    def action_names(self) -> list[str]:
        return ["slide"]

    def objects(self) -> list[str]:
        return sorted(f"t{n}" for n in range(1, self.size * self.size))

    def paper_action_form(self, action: str) -> str:
        return action

    def state_facts(self, state) -> list[str]:
        return sorted(self._facts(state))

    def goal_facts(self) -> list[str]:
        return sorted(f for f in self._facts(self.goal) if f.startswith("at("))

    def unmet_goals(self, state) -> list[str]:
        have = set(self._facts(state))
        return [f for f in self.goal_facts() if f not in have]

    def describe_state(self, state) -> str:
        rows = [" ".join(f"{v:>2}" if v else " _" for v in state[r * self.size:(r + 1) * self.size])
                for r in range(self.size)]
        return "The board, row by row (_ is the blank):\n" + "\n".join(rows)

    def describe_goal(self) -> str:
        return "Reach the board\n" + self.describe_state(self.goal).split("\n", 1)[1]

    def describe_domain(self, variant: str = "") -> str:
        return (f"A {self.size}x{self.size} sliding-tile puzzle. One action, slide(tN,DIR), moves tile N one cell "
                "in direction DIR (up, down, left or right) into the blank cell next to it.")

    def _facts(self, state):
        for index, value in enumerate(state):
            row, col = divmod(index, self.size)
            yield f"at(t{value},r{row},c{col})" if value else f"blank(r{row},c{col})"


def scrambled(size: int, seed: int, moves: int) -> TilesWorld:
    """The solved board after ``moves`` random slides (never undoing the last one)."""
    world = TilesWorld(size, tuple(list(range(1, size * size)) + [0]))
    rng = random.Random(seed)
    state, last = world.goal, None
    for _ in range(moves):
        options = [a for a in world.valid_actions(state) if a != last]
        action = rng.choice(options)
        state = world.step(state, action)
        tile, direction = _ACTION.fullmatch(action).groups()
        last = f"slide(t{tile},{ {'up': 'down', 'down': 'up', 'left': 'right', 'right': 'left'}[direction]})"
    return TilesWorld(size, state)


def open_tiles(problem: str) -> TilesWorld | None:
    """Sliding-tile puzzles: .tiles files and tiles:NxN/seed=S/moves=M URIs."""
    found = _URI.match(problem)
    if found:
        return scrambled(int(found.group(1)), int(found.group(2) or 0), int(found.group(3) or 10))
    path = Path(problem)
    if path.suffix != ".tiles" or not path.is_file():
        return None  # not ours: another world model may read it
    data = json.loads(path.read_text())
    size = int(data["size"])
    return TilesWorld(size, tuple(v for row in data["start"] for v in row))


open_tiles.suffixes = (".tiles",)
open_tiles.description = "sliding-tile puzzles (example plugin)"
