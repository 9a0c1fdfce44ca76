"""The package's imports form a DAG, and each layer imports only the layers below it."""

from __future__ import annotations

import ast
import graphlib
from pathlib import Path

import sgim

ROOT = Path(sgim.__file__).parent

#: layers, bottom up: a module may import from its own layer or the layers below
LAYERS: list[set[str]] = [
    {"sgim", "sgim.types", "sgim.spaces", "sgim.config", "sgim.io", "sgim.provenance"},
    {"sgim.competence", "sgim.memory", "sgim.budget", "sgim.envs"},
    {"sgim.interest", "sgim.inverse", "sgim.lowlevel"},
    {"sgim.learners", "sgim.sets", "sgim.teaching"},
    {"sgim.experiment"},
    {"sgim.sweep"},
    {"sgim.analysis"},
    {"sgim.cli"},
]

#: inside ``sweep`` and ``analysis``, the sibling modules each one may import (its job's inputs)
SIBLINGS: dict[str, set[str]] = {
    "sgim.sweep.records": set(),
    "sgim.sweep.executors": set(),
    "sgim.sweep.preset": {"sgim.sweep.records"},
    "sgim.sweep.runner": {"sgim.sweep.records", "sgim.sweep.preset", "sgim.sweep.executors"},
    "sgim.analysis.statistics": set(),
    "sgim.analysis.measures": set(),
    "sgim.analysis.claims": {"sgim.analysis.statistics", "sgim.analysis.measures"},
}


def _module_name(path: Path) -> str:
    parts = ["sgim", *path.relative_to(ROOT).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in ROOT.rglob("*.py")}


def _runtime_imports(tree: ast.AST) -> list[str]:
    """Every ``sgim`` import, at any depth (functions included), except ``if TYPE_CHECKING``."""
    found: list[str] = []

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            for child in node.orelse:
                visit(child)
            return
        if isinstance(node, ast.Import):
            found.extend(a.name for a in node.names if a.name.split(".")[0] == "sgim")
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module.split(".")[0] == "sgim":
                found.extend(f"{node.module}.{a.name}" for a in node.names)
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    return found


def _graph() -> dict[str, set[str]]:
    mods = _modules()
    graph: dict[str, set[str]] = {m: set() for m in mods}
    for name, path in mods.items():
        for imp in _runtime_imports(ast.parse(path.read_text())):
            parts = imp.split(".")
            # `from sgim.a import b` names module sgim.a.b or an attribute of sgim.a; importing
            # runs every enclosing package's __init__ that is not already running (an ancestor)
            for i in range(1, len(parts) + 1):
                target = ".".join(parts[:i])
                if target in mods and target != name and not name.startswith(target + "."):
                    graph[name].add(target)
    return graph


def _layer(module: str) -> int:
    for i, layer in enumerate(LAYERS):
        if any(module == top or module.startswith(top + ".") for top in layer - {"sgim"}):
            return i
    assert module == "sgim", f"{module} belongs to no layer: add it to LAYERS"
    return 0


def test_imports_form_a_dag() -> None:
    graph = _graph()
    assert len(graph) > 40
    graphlib.TopologicalSorter(graph).prepare()  # raises CycleError on a cycle


def test_no_import_runs_back_up_a_layer() -> None:
    upward = [
        f"{m} -> {t}" for m, targets in _graph().items() for t in targets if _layer(t) > _layer(m)
    ]
    assert not upward, upward


def test_sweep_and_analysis_modules_import_only_their_inputs() -> None:
    graph = _graph()
    extra = {}
    for module, allowed in SIBLINGS.items():
        package = module.rsplit(".", 1)[0]
        siblings = {t for t in graph[module] if t.startswith(package + ".")}
        if siblings - allowed:
            extra[module] = sorted(siblings - allowed)
    assert not extra, extra


def test_the_learner_registry_is_complete_at_import() -> None:
    from sgim.learners import LEARNERS

    assert {"random", "goal-random", "sagg-riac", "sgim-d", "demos-only"} <= set(LEARNERS)
