"""Cutting a function out of a model's reply, the way AutoToS does (text only: nothing runs here).

AutoToS takes the first fenced block (or the whole reply when it has no fence) whose first
``def`` line names a successor or a goal function, keeps that function up to the first line
that starts with a letter again, and moves the lines above the ``def`` (imports, helpers) into
the function's body, under a one-line timing decorator. Line numbers in the tracebacks it
feeds back count in that rewritten text, so qplan rewrites it the same way; the code is then
compiled and run only inside the sandbox.
"""

from __future__ import annotations

import re

DECORATOR = "@exit_after(1)"


def _function_text(block: str) -> str:
    rows = block.split("\n")
    start = next((i for i, row in enumerate(rows) if row.startswith("def ")), None)
    if start is None:
        return ""
    head = rows[start].lower()
    if "successor" not in head and "goal" not in head:
        return ""
    body = [DECORATOR, rows[start]] + [f"    {row}" for row in rows[:start]]
    for row in rows[start + 1:]:
        if row and row[0].isalpha():
            break
        body.append(row)
    return "\n".join(body)


def _without_language(block: str) -> str:
    return block[6:].strip() if block.startswith(("python", "Python")) else block


def function_code(reply: str) -> str | None:
    """The rewritten function AutoToS would run, or None when the reply has none."""
    text = reply.replace("<|endoftext|>", "")
    pieces = text.split("```")
    if len(pieces) == 1:
        code = _function_text(_without_language(pieces[0]))
        return code or None
    for index, piece in enumerate(pieces):
        if index % 2 == 0 or "def " not in piece:
            continue
        code = _function_text(_without_language(piece))
        if code:
            return code
    return None


def prepared(reply: str) -> str | None:
    """What AutoToS hands to ``exec``: the function text with stray backticks stripped."""
    if not reply.strip():
        return None
    code = function_code(reply)
    return code.strip("`") if code else None


DEF_LINE = re.compile(r"def\s+([a-zA-Z_][a-zA-Z0-9_]*)\s*\(.*\):")
