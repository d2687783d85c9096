"""What stays unsupported (numeric fluents, durative actions), reported with file and line.

Fast Downward's translator reads classical PDDL with action costs; it refuses the rest with
messages that name no line. This scan runs first, over qplan's own line-tracking reader, so
the refusal says which requirement is missing and where the file uses it.
"""

from __future__ import annotations

from pathlib import Path

from qplan.core.errors import PDDLError
from qplan.domains.pddl.sexpr import SExpr, parse
from qplan.domains.pddl.task import read_text

_TEMPORAL_REQUIREMENTS = {":durative-actions", ":duration-inequalities", ":continuous-effects",
                          ":timed-initial-literals", ":time"}
_NUMERIC_REQUIREMENTS = {":numeric-fluents", ":fluents"}
_COMPARISONS = {"<", ">", "<=", ">="}
_NUMERIC_EFFECTS = {"increase", "decrease", "assign", "scale-up", "scale-down"}


def check_supported(path: str | Path, kind: str) -> SExpr:
    """Parse ``path`` and raise PDDLError at the first numeric or temporal construct."""
    tree = parse(read_text(path, kind), str(path))
    _walk(tree, str(path))
    return tree


def _fail(src: str, node: SExpr, requirement: str, what: str) -> None:
    raise PDDLError(f"{src}:{node.line}: {what} needs {requirement}, which qplan does not support "
                    f"(classical PDDL with action costs only)")


def _walk(node: SExpr, src: str) -> None:
    if not node or isinstance(node[0], list):
        for child in node:
            if isinstance(child, list):
                _walk(child, src)
        return
    head = node[0]
    if head == ":requirements":
        for req in node[1:]:
            if req in _TEMPORAL_REQUIREMENTS:
                _fail(src, node, req, "the requirement list")
            if req in _NUMERIC_REQUIREMENTS:
                _fail(src, node, req, "the requirement list")
    elif head == ":durative-action":
        _fail(src, node, ":durative-actions", f"durative action {node[1] if len(node) > 1 else ''}".strip())
    elif head in _COMPARISONS:
        _fail(src, node, ":numeric-fluents", f"the comparison ({head} ...)")
    elif head in _NUMERIC_EFFECTS and len(node) > 1 and not _is_total_cost(node[1]):
        _fail(src, node, ":numeric-fluents", f"the effect ({head} {_text(node[1])} ...)")
    elif head == ":metric" and len(node) > 2 and not _is_total_cost(node[2]):
        _fail(src, node, ":numeric-fluents", f"the metric {_text(node[2])}")
    for child in node[1:]:
        if isinstance(child, list):
            _walk(child, src)


def _is_total_cost(expr) -> bool:
    return isinstance(expr, list) and len(expr) == 1 and expr[0] == "total-cost"


def _text(expr) -> str:
    if isinstance(expr, list):
        return "(" + " ".join(_text(e) for e in expr) + ")"
    return str(expr)
