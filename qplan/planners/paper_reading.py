"""The paper's code's strict reading of ToI and ReAct answers (``parse=paper``).

The first match of ``<Marker>:\\s*(.+)`` is taken, nothing else. Actions must equal, after
spaces are removed, an action as the prompt spelled it (pddlgym's ``stack(a:default,b:default)``).
Each reader raises ParseError with the reason, which becomes the re-prompt's error line.
"""

from __future__ import annotations

import re
from collections.abc import Mapping

from qplan.planners.parsing import RATINGS, ParseError


def first_marked(text: str, marker: str) -> str | None:
    match = re.search(re.escape(marker) + r":\s*(.+)", text)
    return match.group(1) if match else None


def paper_actions(text: str, offered: Mapping[str, str], count: int | None) -> list[str]:
    """The proposed actions, as the canonical actions ``offered`` maps their spelling to.

    ``count``: the number of pieces the line must hold (None: any). A repeated action is
    returned once.
    """
    line = first_marked(text, "Actions")
    if line is None:
        raise ParseError("no line 'Actions: <action 1>, <action 2>, ...' was found")
    pieces = [piece.replace(" ", "") for piece in line.split(", ")]
    if count is not None and len(pieces) != count:
        raise ParseError(f"{len(pieces)} actions were given but {count} were asked for")
    chosen: list[str] = []
    for piece in pieces:
        if piece not in offered:
            raise ParseError(f"'{piece}' is not one of the valid actions of this state")
        if offered[piece] not in chosen:
            chosen.append(offered[piece])
    return chosen


def paper_action(text: str, valid: Mapping[str, str]) -> str:
    line = first_marked(text, "Action")
    if line is None:
        raise ParseError("no line 'Action: <action>' was found")
    piece = line.replace(" ", "")
    if piece not in valid:
        raise ParseError(f"'{piece}' is not one of the valid actions of this state")
    return valid[piece]


def paper_rating(text: str) -> str:
    line = first_marked(text, "Rating")
    if line is None:
        raise ParseError("no line 'Rating: <sure, maybe or impossible>' was found")
    rating = line.lower()
    if rating not in RATINGS:
        raise ParseError(f"the rating '{line}' is not sure, maybe or impossible")
    return rating
