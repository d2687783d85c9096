"""The layering rule, checked on every import statement of the package (lazy ones included):
cli -> bench -> planners -> (llm, core); domains -> core; nothing imports upwards."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "qplan"

# layer -> the qplan layers it may import (besides itself and the top-level ``qplan``)
ALLOWED = {
    "core": set(),
    "data": set(),
    "llm": {"core"},
    "domains": {"core", "data"},
    "planners": {"core", "llm"},
    "bench": {"core", "data", "domains", "llm", "planners"},
    "cli": {"core", "data", "domains", "llm", "planners", "bench"},
}


def imported_modules(path: Path) -> list[tuple[int, str]]:
    tree = ast.parse(path.read_text(), filename=str(path))
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.append((node.lineno, node.module))
            # ``from qplan import domains`` names the layer in the imported names
            if node.module == "qplan":
                found += [(node.lineno, f"qplan.{alias.name}") for alias in node.names]
    return found


def violations(package: Path = PACKAGE) -> list[str]:
    out = []
    for path in sorted(package.rglob("*.py")):
        parts = path.relative_to(package).parts
        layer = parts[0] if len(parts) > 1 else None
        if layer is None:
            continue  # qplan/__init__.py, qplan/__main__.py
        for line, module in imported_modules(path):
            names = module.split(".")
            if names[0] != "qplan" or len(names) < 2 or names[1] in ("__version__",):
                continue
            target = names[1]
            if target != layer and target not in ALLOWED[layer]:
                out.append(f"{path.relative_to(package.parent)}:{line} ({layer}) imports {module}")
    return out


def test_no_module_imports_against_the_layering():
    assert violations() == []


def test_every_layer_is_known():
    layers = {p.name for p in PACKAGE.iterdir() if p.is_dir() and (p / "__init__.py").is_file()}
    assert layers == set(ALLOWED)


@pytest.mark.parametrize("layer,forbidden", [("planners", "qplan.domains.load"), ("domains", "qplan.planners.bfs"),
                                             ("core", "qplan.llm.client"), ("llm", "qplan.bench.run")])
def test_a_forbidden_import_is_caught(tmp_path, layer, forbidden):
    fake = tmp_path / "qplan"
    (fake / layer).mkdir(parents=True)
    for name in ALLOWED:
        (fake / name).mkdir(exist_ok=True)
    (fake / layer / "bad.py").write_text(f"def later():\n    import {forbidden}\n")
    assert violations(fake) == [f"qplan/{layer}/bad.py:2 ({layer}) imports {forbidden}"]
