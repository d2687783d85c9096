"""Reading and writing action strings: canonical ``unstack(a,b)`` and IPC ``(unstack a b)``."""

from __future__ import annotations

import re
from collections.abc import Collection

from qplan.core.errors import ActionSyntaxError

_NAME = r"[A-Za-z][\w\-]*"
_CALL = re.compile(rf"^({_NAME})\s*\((.*)\)$", re.S)
_IPC = re.compile(rf"^\(\s*({_NAME})((?:\s+[^\s()]+)*)\s*\)$", re.S)
_BARE = re.compile(rf"^({_NAME})((?:\s+[^\s()]+)*)$", re.S)
_TYPE_SUFFIX = re.compile(r":[\w\-]+$")


def split_action(text: str) -> tuple[str, tuple[str, ...]]:
    """Split an action into lower-case name and arguments.

    Accepts ``stack(a,b)``, ``Stack(A, B)``, ``stack(a:default,b:default)``, ``(stack a b)``
    and ``stack a b``; raises ActionSyntaxError for anything else.
    """
    cleaned = text.strip().rstrip(".;").strip()
    match = _CALL.match(cleaned)
    if match:
        name, inner = match.group(1), match.group(2).strip()
        raw_args = [a for a in re.split(r"[,\s]+", inner) if a] if inner else []
    else:
        match = _IPC.match(cleaned) or _BARE.match(cleaned)
        if not match:
            raise ActionSyntaxError(f"cannot read {text.strip()!r} as an action")
        name, raw_args = match.group(1), match.group(2).split()
    args = []
    for arg in raw_args:
        arg = _TYPE_SUFFIX.sub("", arg.strip())
        if not arg or not re.fullmatch(r"[\w\-]+", arg):
            raise ActionSyntaxError(f"cannot read {text.strip()!r} as an action")
        args.append(arg.lower())
    return name.lower(), tuple(args)


def format_action(name: str, args: tuple[str, ...] | list[str]) -> str:
    return f"{name}({','.join(args)})"


def to_ipc(action: str) -> str:
    """``stack(a,b)`` -> ``(stack a b)``."""
    name, args = split_action(action)
    return "(" + " ".join((name, *args)) + ")"


def pddlgym_form(action: str, type_of: dict[str, str], typed: bool) -> str:
    """pddlgym's spelling of an action, ``unstack(a:default,b:default)``, as the paper's prompts
    wrote it: each argument with its type, ``default`` for untyped domains and plain objects."""
    name, args = split_action(action)
    spelled = []
    for arg in args:
        typ = type_of.get(arg, "object")
        spelled.append(f"{arg}:{'default' if not typed or typ == 'object' else typ}")
    return f"{name}({','.join(spelled)})"


def atom_text(atom: tuple[str, ...]) -> str:
    """``("on", "a", "b")`` -> ``on(a,b)``; a nullary atom is just its name."""
    return f"{atom[0]}({','.join(atom[1:])})" if len(atom) > 1 else atom[0]


# -- actions inside free text (a model's answer) -------------------------------------

# Markdown decoration; an underscore inside a word is part of a name (switch_on, turn_to).
_DECOR = re.compile(r"[*`#>]+|(?<!\w)_+|_+(?!\w)")
_LIST_MARK = re.compile(r"^\s*(?:[-*•+]|\(?\d+[.):]|step\s*\d+\s*[:.)-]?|action\s*\d+\s*[:.)-])\s*", re.I)
_CALL_IN_TEXT = re.compile(r"(?<![\w\-])[A-Za-z][\w\-]*\([\w\-:,\s]*\)")
_IPC_IN_TEXT = re.compile(r"\(\s*[A-Za-z][\w\-]*(?:\s+[\w\-:]+)*\s*\)")
_BARE_PIECE = re.compile(r"^[A-Za-z][\w\-]*(?:\s+[\w\-:]+){0,6}$")


def clean_text(text: str) -> str:
    """Text without markdown emphasis, headings and quotes."""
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
    segment = clean_text(segment)
    known = {n.lower() for n in known_names}
    found = [m.group(0).strip() for m in re.finditer(f"{_CALL_IN_TEXT.pattern}|{_IPC_IN_TEXT.pattern}", segment)]
    if not found:
        for raw_line in re.split(r"[\n;]|->|→", segment):
            for piece in raw_line.split(","):
                piece = _LIST_MARK.sub("", piece).strip().rstrip(".").strip()
                # Bare words are an action only when they start with an action's name.
                if piece and _BARE_PIECE.match(piece) and (not known or _name(piece) in known):
                    found.append(piece)
    if known:
        named = [a for a in found if _name(a) in known]
        if named:
            found = named
    return found
