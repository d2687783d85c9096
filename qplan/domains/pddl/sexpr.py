"""A small S-expression reader for PDDL that reports where the text goes wrong."""

from __future__ import annotations

import re

from qplan.core.errors import PDDLError

_TOKEN = re.compile(r"\(|\)|[^\s()]+")


class SExpr(list):
    """A parenthesised list that remembers the line it starts on."""

    line: int = 0


def strip_comments(text: str) -> str:
    return "\n".join(line.split(";", 1)[0] for line in text.splitlines())


def parse(text: str, source: str = "<pddl>") -> SExpr:
    """Parse exactly one top-level expression; atoms are lower-cased (PDDL is case-insensitive)."""
    stack: list[SExpr] = []
    top: SExpr | None = None
    for line_no, line in enumerate(strip_comments(text).splitlines(), start=1):
        for match in _TOKEN.finditer(line):
            token = match.group(0)
            if token == "(":
                node = SExpr()
                node.line = line_no
                if stack:
                    stack[-1].append(node)
                elif top is not None:
                    raise PDDLError(f"{source}:{line_no}: text after the end of the definition")
                stack.append(node)
            elif token == ")":
                if not stack:
                    raise PDDLError(f"{source}:{line_no}: unbalanced ')'")
                node = stack.pop()
                if not stack:
                    top = node
            else:
                if not stack:
                    raise PDDLError(f"{source}:{line_no}: '{token}' outside any parenthesis")
                stack[-1].append(token.lower())
    if stack:
        raise PDDLError(f"{source}:{stack[-1].line}: '(' is never closed")
    if top is None:
        raise PDDLError(f"{source}: empty file, expected (define ...)")
    return top
