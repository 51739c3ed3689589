"""The layers: the stages of ``aspect_dist`` import only themselves and the stages below them, the
mathematics imports no executor, and the tree's imports have no cycle."""

import ast
import shutil
import subprocess
import sys
from pathlib import Path

import networkx as nx
import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("aspect_dist", "scheduler", "workers")
EXECUTION = ("scheduler", "workers", "dask", "distributed", "mpi4py")
# the stages of the algorithm, lowest first: each may import those before it, never one after
STAGES = ("continuation", "curves", "surfaces", "events", "graph", "pictures")
BASE = "aspect_dist.errors"          # below every stage
COMMAND_LINE = "aspect_dist.cli"     # the one module that wires an executor


def _module_name(path: Path, root: Path) -> str:
    parts = path.relative_to(root).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path, root: Path) -> set[str]:
    """Every module ``path`` imports, at any depth of its code (function bodies too)."""
    name = _module_name(path, root)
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


def _stage(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if parts[0] == "aspect_dist" and len(parts) > 1 and parts[1] in STAGES else None


def _allowed(module: str, target: str) -> bool:
    """May ``module`` import ``target``?"""
    if target.split(".")[0] in EXECUTION:
        return module == COMMAND_LINE or module.split(".")[0] in ("scheduler", "workers")
    if target.split(".")[0] != "aspect_dist" or target == BASE or target.startswith(BASE + "."):
        return True
    if module.split(".")[0] in ("scheduler", "workers"):          # they run the engine's tasks
        return _stage(target) == "continuation"
    stage = _stage(module)
    if stage is None:                    # the package's entry and the command line sit on top
        return module != BASE
    target_stage = _stage(target)
    return target_stage is not None and STAGES.index(target_stage) <= STAGES.index(stage)


def layer_violations(root: Path) -> list[str]:
    """``"MODULE imports TARGET"`` for every import under ``root`` that breaks the order."""
    out = []
    for path in sorted(p for pkg in PACKAGES for p in (root / pkg).rglob("*.py")):
        module = _module_name(path, root)
        out += [f"{module} imports {t}" for t in sorted(_imports(path, root)) if not _allowed(module, t)]
    return out


def test_the_stages_import_only_themselves_and_those_below():
    assert layer_violations(ROOT) == []


def test_every_stage_is_a_folder_of_the_package():
    assert sorted(p.name for p in (ROOT / "aspect_dist").iterdir() if (p / "__init__.py").exists()) == sorted(STAGES)


@pytest.mark.parametrize("module, line, expected", [
    ("continuation/solve.py", "from ..graph.contour import Aspect",
     "aspect_dist.continuation.solve imports aspect_dist.graph.contour"),
    ("surfaces/rays.py", "from ..events import equations", "aspect_dist.surfaces.rays imports aspect_dist.events"),
    ("events/tracing.py", "import aspect_dist.cli", "aspect_dist.events.tracing imports aspect_dist.cli"),
    ("curves/tracer.py", "from .. import solve", "aspect_dist.curves.tracer imports aspect_dist"),
    ("graph/contour/aspect.py", "from workers import BACKENDS", "aspect_dist.graph.contour.aspect imports workers"),
    ("errors.py", "from .continuation import plain", "aspect_dist.errors imports aspect_dist.continuation"),
])
def test_a_planted_upward_import_is_found(tmp_path, module, line, expected):
    for pkg in PACKAGES:
        shutil.copytree(ROOT / pkg, tmp_path / pkg, ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"))
    planted = tmp_path / "aspect_dist" / module
    planted.write_text(planted.read_text() + f"\n\ndef _planted():\n    {line}\n")
    found = layer_violations(tmp_path)
    assert found and all(v.startswith(expected) for v in found), found


def test_import_aspect_dist_loads_no_executor():
    code = ("import sys, aspect_dist; "
            f"print(sorted(m for m in sys.modules if m.split('.')[0] in {EXECUTION!r}))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.strip() == "[]"


def test_the_import_graph_has_no_cycle():
    modules = {_module_name(p, ROOT): p for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py")}
    graph = nx.DiGraph()
    for name, path in modules.items():
        graph.add_node(name)
        for target in _imports(path, ROOT):
            if target in modules and target != name:
                graph.add_edge(name, target)
    assert list(nx.simple_cycles(graph)) == []
    assert graph.number_of_edges() > 50              # the scan saw the tree
