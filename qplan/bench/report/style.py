"""One look per planner in every figure: a colour, a marker and a line style.

Colours are the Okabe-Ito set (told apart with the common colour-vision deficiencies) for the
planners the paper compares, fixed by name so a planner keeps its colour from figure to
figure and report to report; other names get a colour from a second set by a stable digest.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

_FIXED = {
    "boomerang": ("#0072B2", "o"),
    "toi-dfs": ("#D55E00", "s"),
    "toi-bfs": ("#E69F00", "^"),
    "react": ("#009E73", "D"),
    "react-select": ("#56B4E9", "v"),
    "reflexion": ("#CC79A7", "P"),
    "io": ("#8C6D31", "X"),
    "io-p": ("#B5A642", "x"),
    "io-cot": ("#6B4C9A", "h"),
    "io-cot-p": ("#9E9AC8", "H"),
    "classical": ("#000000", "*"),
    "bfs": ("#7F7F7F", "p"),
}
_EXTRA = ["#1B9E77", "#7570B3", "#E7298A", "#66A61E", "#A6761D", "#666666", "#E41A1C", "#377EB8", "#984EA3"]
_MARKERS = ["o", "s", "^", "D", "v", "P", "X", "h", "<", ">", "*", "p"]
LINES = ["-", "--", "-.", ":", (0, (5, 1, 1, 1, 1, 1)), (0, (1, 1))]


@dataclass(frozen=True)
class Look:
    colour: str
    marker: str


def look(planner: str) -> Look:
    if planner in _FIXED:
        colour, marker = _FIXED[planner]
        return Look(colour, marker)
    digest = int(hashlib.sha256(planner.encode()).hexdigest(), 16)
    return Look(_EXTRA[digest % len(_EXTRA)], _MARKERS[(digest // len(_EXTRA)) % len(_MARKERS)])


def line_style(index: int):
    """Distinct dash patterns for the curves of one figure, in drawing order."""
    return LINES[index % len(LINES)]
