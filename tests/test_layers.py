"""The layers: the mathematics imports no executor, and the tree's imports have no cycle."""

import ast
import subprocess
import sys
from pathlib import Path

import networkx as nx

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("aspect_dist", "scheduler", "workers")
EXECUTION = ("scheduler", "workers", "dask", "distributed", "mpi4py")


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path) -> set[str]:
    """Every module ``path`` imports, at any depth of its code (function bodies too)."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            found.add(base)
            found |= {f"{base}.{a.name}" for a in node.names}     # `from . import tasks`
    return found


def _sources():
    return [p for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py")]


def test_import_aspect_dist_loads_no_executor():
    code = ("import sys, aspect_dist; "
            f"print(sorted(m for m in sys.modules if m.split('.')[0] in {EXECUTION!r}))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.strip() == "[]"


def test_no_module_of_aspect_dist_imports_an_executor():
    offenders = {}
    for path in (ROOT / "aspect_dist").rglob("*.py"):
        if path.name == "cli.py":                  # the one place that wires an executor
            continue
        bad = sorted(m for m in _imports(path) if m.split(".")[0] in EXECUTION)
        if bad:
            offenders[path.name] = bad
    assert offenders == {}


def test_the_import_graph_has_no_cycle():
    modules = {_module_name(p): p for p in _sources()}
    graph = nx.DiGraph()
    for name, path in modules.items():
        graph.add_node(name)
        for target in _imports(path):
            if target in modules and target != name:
                graph.add_edge(name, target)
    assert list(nx.simple_cycles(graph)) == []
    assert graph.number_of_edges() > 50              # the scan saw the tree
