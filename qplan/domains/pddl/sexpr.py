"""A small S-expression reader for PDDL that reports where the text goes wrong."""

from __future__ import annotations

import re

from qplan.core.errors import PDDLError

# A "?" always starts a token: IPC files write "(aircraft?a)", which planners read as two.
_TOKEN = re.compile(r"\(|\)|\?[^\s()?]*|[^\s()?]+")
# What PDDL's grammar allows as a token: names (a letter, then letters, digits, '-' and '_'),
# variables (?name), keywords (:name), numbers, and the few operator symbols of ADL and
# action costs. Anything else (quotes, slashes, angle brackets, ...) is refused when the file
# is read, so no such name reaches a file name, a prompt or an action string.
_GRAMMAR_TOKEN = re.compile(r"[?:]?[a-z][a-z0-9_\-]*|-|[-+]?[0-9]+(\.[0-9]+)?|=|<|>|<=|>=|\*|/|\+")
MAX_DEPTH = 100  # STRIPS and ADL files nest a few levels; far deeper is not a planning task
_SECTION_HEADS = {":requirements", ":types", ":constants", ":predicates", ":functions", ":action",
                  ":derived", ":durative-action", ":domain", ":objects", ":init", ":goal", ":metric",
                  ":constraints"}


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
                if len(stack) > MAX_DEPTH:
                    raise PDDLError(f"{source}:{line_no}: parentheses nested more than {MAX_DEPTH} deep; "
                                    "qplan reads classical PDDL, which never needs that")
            elif token == ")":
                if not stack:
                    raise PDDLError(f"{source}:{line_no}: unbalanced ')'")
                node = stack.pop()
                if not stack:
                    top = node
            else:
                if not stack:
                    raise PDDLError(f"{source}:{line_no}: '{_shown(token)}' outside any parenthesis")
                word = token.lower()
                if not _GRAMMAR_TOKEN.fullmatch(word):
                    raise PDDLError(f"{source}:{line_no}: '{_shown(token)}' is not a PDDL name (a name starts "
                                    "with a letter and holds only letters, digits, '-' and '_')")
                stack[-1].append(word)
    if stack:
        raise PDDLError(f"{source}:{_unclosed_line(stack[0])}: '(' is never closed")
    if top is None:
        raise PDDLError(f"{source}: empty file, expected (define ...)")
    return top


def _shown(token: str, width: int = 40) -> str:
    return token if len(token) <= width else token[: width - 1] + "…"


def _unclosed_line(root: SExpr) -> int:
    """The line of the '(' most likely left open.

    When one ')' is missing, every later ')' closes the expression before it, so the one left
    open at the end is always the outermost. The missing one shows where a section such as
    (:action ...) ends up inside another expression: the expression holding it was not closed.
    """
    found: list[SExpr] = []

    def holder(node: SExpr) -> None:
        for child in node:
            if isinstance(child, list):
                if node is not root and child and child[0] in _SECTION_HEADS:
                    found.append(node)
                    return
                holder(child)
                if found:
                    return

    holder(root)
    return found[0].line if found else root.line
