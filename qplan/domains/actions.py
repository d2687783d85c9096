"""Reading and writing action strings: canonical ``unstack(a,b)`` and IPC ``(unstack a b)``."""

from __future__ import annotations

import re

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


def atom_text(atom: tuple[str, ...]) -> str:
    """``("on", "a", "b")`` -> ``on(a,b)``; a nullary atom is just its name."""
    return f"{atom[0]}({','.join(atom[1:])})" if len(atom) > 1 else atom[0]
