"""Reading a model's answer: the marked line ("Action Sequence:", "Actions:", "Action:",
"Rating:", "State:") and the actions in it.

Tolerant by default: case, spacing, markdown emphasis and headings, numbering, bullets,
trailing periods, ``:default`` suffixes, IPC form ``(stack a b)``, one action per line or a
comma-separated list, prose around the actions. ``paper_sequence`` reproduces the paper's
own, stricter reading.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Collection

RATINGS = ("sure", "maybe", "impossible")
_RATING_WORDS = {"sure": "sure", "certain": "sure", "definitely": "sure", "maybe": "maybe", "likely": "maybe",
                 "possible": "maybe", "unsure": "maybe", "impossible": "impossible", "unlikely": "impossible"}
# Markdown decoration; an underscore inside a word is part of a name (switch_on, turn_to).
_DECOR = re.compile(r"[*`#>]+|(?<!\w)_+|_+(?!\w)")
_LIST_MARK = re.compile(r"^\s*(?:[-*•+]|\(?\d+[.):]|step\s*\d+\s*[:.)-]?|action\s*\d+\s*[:.)-])\s*", re.I)
_CALL = re.compile(r"(?<![\w\-])[A-Za-z][\w\-]*\([\w\-:,\s]*\)")
_IPC = re.compile(r"\(\s*[A-Za-z][\w\-]*(?:\s+[\w\-:]+)*\s*\)")
_BARE = re.compile(r"^[A-Za-z][\w\-]*(?:\s+[\w\-:]+){0,6}$")


class ParseError(ValueError):
    """The answer lacks the marked line the prompt asked for, or it holds nothing usable."""


def _clean(text: str) -> str:
    return _DECOR.sub("", text)


def _name(action: str) -> str:
    return re.match(r"\(?\s*([A-Za-z][\w\-]*)", action).group(1).lower()


def find_actions(segment: str, known_names: Collection[str] = ()) -> list[str]:
    """Actions in a piece of text, in order.

    Call forms ``stack(a,b)`` and IPC forms ``(stack a b)`` are picked out of any prose;
    only when there are none are comma- or line-separated bare words (``stack a b``) used.
    With ``known_names``, bare words must start with a known action name, and pieces naming
    no known action are dropped if any piece does (a lone ``fly(a)`` is kept, to be refused).
    """
    segment = _clean(segment)
    known = {n.lower() for n in known_names}
    found = [m.group(0).strip() for m in re.finditer(f"{_CALL.pattern}|{_IPC.pattern}", segment)]
    if not found:
        for raw_line in re.split(r"[\n;]|->|→", segment):
            for piece in raw_line.split(","):
                piece = _LIST_MARK.sub("", piece).strip().rstrip(".").strip()
                # Bare words are an action only when they start with an action's name.
                if piece and _BARE.match(piece) and (not known or _name(piece) in known):
                    found.append(piece)
    if known:
        named = [a for a in found if _name(a) in known]
        if named:
            found = named
    return found


def _marker_positions(text: str, markers: tuple[str, ...]) -> list[re.Match]:
    pattern = re.compile(r"(?<![A-Za-z])(?:" + "|".join(re.escape(m) for m in markers) + r")\s*:", re.I)
    return list(pattern.finditer(text))


def marked_text(text: str, markers: tuple[str, ...], accept: Callable[[str], bool]) -> str | None:
    """The text after the last marker whose line (or, when that line holds nothing acceptable,
    the block of lines after it) passes ``accept``."""
    cleaned = _clean(text)
    for match in reversed(_marker_positions(cleaned, markers)):
        after = cleaned[match.end():]
        line, _, rest = after.partition("\n")
        if accept(line):
            return line.strip()
        block = []
        for following in rest.splitlines():
            if not following.strip():
                if block:
                    break
                continue
            if block and re.match(r"^\s*[A-Z][A-Za-z ]{1,30}:", following) and not accept(following):
                break
            block.append(following.strip())
        joined = "\n".join(block)
        if block and accept(line + "\n" + joined):
            return (line.strip() + "\n" + joined).strip()
    return None


def parse_action_list(text: str, markers: tuple[str, ...], known_names: Collection[str] = (),
                      finder: Callable[[str], list[str]] | None = None) -> list[str]:
    """The actions after the marker; ParseError when there is no such marker or no action.

    ``finder`` reads actions out of text for worlds whose actions are not PDDL-shaped (the
    cooking world's sentences); by default ``find_actions`` with ``known_names``.
    """
    find = finder or (lambda segment: find_actions(segment, known_names))
    section = marked_text(text, markers, lambda s: bool(find(s)))
    if section is None:
        if not _marker_positions(_clean(text), markers):
            raise ParseError(f"no line starting with '{markers[0]}:'")
        raise ParseError(f"the '{markers[0]}:' line holds no action")
    return find(section)


def parse_single_action(text: str, markers: tuple[str, ...] = ("Action",), known_names: Collection[str] = (),
                        finder: Callable[[str], list[str]] | None = None) -> str:
    return parse_action_list(text, markers, known_names, finder)[0]


def _rating_of(section: str) -> str | None:
    for word in re.findall(r"[a-z]+", section.lower()):
        if word in _RATING_WORDS:
            return _RATING_WORDS[word]
    return None


def parse_rating(text: str) -> str:
    section = marked_text(text, ("Rating", "Evaluation", "Value"), lambda s: _rating_of(s) is not None)
    if section is None:
        if not _marker_positions(_clean(text), ("Rating",)):
            raise ParseError("no line starting with 'Rating:'")
        raise ParseError("the rating is not one of sure / maybe / impossible")
    return _rating_of(section)


def parse_state_id(text: str) -> int:
    section = marked_text(text, ("State ID", "State Id", "State"), lambda s: re.search(r"\d+", s) is not None)
    if section is None:
        raise ParseError("no line 'State: <id>' with a state number")
    return int(re.search(r"\d+", section).group(0))


def paper_sequence(text: str, marker: str = "Action Sequence:") -> list[str]:
    """The paper's own reading: the first non-empty line after the first marker, split on
    ", " with all whitespace removed. Pieces are kept as written (``stack(a:default`` and
    empty pieces included)."""
    index = text.find(marker)
    if index < 0:
        return []
    rest = text[index + len(marker):]
    line = next((ln for ln in rest.splitlines() if ln.strip()), "")
    return [re.sub(r"\s+", "", piece) for piece in line.split(", ")]
