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
    "sandbox": {"core"},
    "planners": {"core", "llm", "sandbox"},
    "bench": {"core", "data", "domains", "llm", "planners", "sandbox"},
    "cli": {"core", "data", "domains", "llm", "planners", "bench", "sandbox"},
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


# Reports are made from files alone: a report module may import qplan.core, the other report
# modules, and the modules that define the result and trace file formats.
REPORT_MAY_IMPORT = ("qplan.core", "qplan.bench.report", "qplan.bench.results", "qplan.bench.tracefile",
                     "qplan.bench.keys")


def report_violations(package: Path = PACKAGE) -> list[str]:
    out = []
    for path in sorted((package / "bench" / "report").rglob("*.py")):
        for line, module in imported_modules(path):
            if module.startswith("qplan.") and not module.startswith(REPORT_MAY_IMPORT):
                out.append(f"{path.relative_to(package.parent)}:{line} (report) imports {module}")
    return out


def test_reports_read_only_result_and_trace_files():
    assert report_violations() == []


def test_a_report_importing_the_runner_is_caught(tmp_path):
    fake = tmp_path / "qplan"
    (fake / "bench" / "report").mkdir(parents=True)
    (fake / "bench" / "report" / "bad.py").write_text("from qplan.bench.run import run_planner\n")
    assert report_violations(fake) == ["qplan/bench/report/bad.py:1 (report) imports qplan.bench.run"]


def module_graph(package: Path = PACKAGE) -> dict[str, set[str]]:
    """Module -> the qplan modules it imports (lazy imports included; a package's ``__init__``
    stands for the package)."""
    modules = {}
    for path in package.rglob("*.py"):
        parts = path.relative_to(package.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        modules[name] = path
    graph: dict[str, set[str]] = {name: set() for name in modules}
    for name, path in modules.items():
        tree = ast.parse(path.read_text(), filename=str(path))
        for node in ast.walk(tree):
            targets = []
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                targets = [f"{node.module}.{a.name}" if f"{node.module}.{a.name}" in modules else node.module
                           for a in node.names]
            for target in targets:
                while target and target not in modules:
                    target = target.rpartition(".")[0]
                if target and target != name and target != package.name:
                    graph[name].add(target)
    return graph


def import_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected groups of more than one module (Tarjan's algorithm, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    cycles = []
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph[child]))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                group = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    group.append(member)
                    if member == node:
                        break
                if len(group) > 1:
                    cycles.append(sorted(group))
    return cycles


def test_no_two_modules_import_each_other_directly_or_in_a_loop():
    assert import_cycles(module_graph()) == []


def test_an_import_loop_is_found(tmp_path):
    fake = tmp_path / "qplan"
    (fake / "bench").mkdir(parents=True)
    (fake / "__init__.py").write_text("")
    (fake / "bench" / "__init__.py").write_text("")
    (fake / "bench" / "a.py").write_text("from qplan.bench import b\n")
    (fake / "bench" / "b.py").write_text("def later():\n    from qplan.bench.c import x\n")
    (fake / "bench" / "c.py").write_text("import qplan.bench.a\n")
    (fake / "bench" / "d.py").write_text("import qplan.bench.a\n")
    assert import_cycles(module_graph(fake)) == [["qplan.bench.a", "qplan.bench.b", "qplan.bench.c"]]
