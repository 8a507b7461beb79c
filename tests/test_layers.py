"""The package's layers: light to import where it is read, one-way, and free of cycles.

Reading or checking a scene must not import numba or scikit-fem (``nem check`` stays fast);
``import nem`` exposes the API without importing either; nothing in ``nem/`` imports
``fem_baseline/`` (the solver registry names its classes by string); the import graph of
``nem/``, read from the source, has no cycle (a function-level import counts: it is the same
dependency, only later).
"""

import ast
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("numba", "skfem")


def _loaded_after(code: str) -> list[str]:
    """The heavy modules loaded by ``code`` run in a fresh interpreter."""
    probe = f"{code}\nimport sys, json\nprint(json.dumps([m for m in {HEAVY} if m in sys.modules]))"
    done = subprocess.run(
        [sys.executable, "-c", probe], cwd=ROOT, capture_output=True, text=True, check=True
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize(
    "code",
    [
        "import nem",
        "from nem.scene import load_scene; load_scene('scenes/paper_drop.toml')",
        "from nem.cli import main; assert main(['check', 'scenes/paper_drop.toml']) == 0",
        "import nem; nem.load_scene('scenes/paper_drop.toml', overrides={'suspension.Np': 0})",
    ],
)
def test_reading_a_scene_imports_neither_numba_nor_scikit_fem(code):
    assert _loaded_after(code) == []


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted((ROOT / "nem").rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


def _imported_names(tree: ast.AST) -> set[str]:
    """Every module name an import statement (at any depth) or ``import_module("...")`` names."""
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            names.add(node.module)
            names.update(f"{node.module}.{alias.name}" for alias in node.names)
        elif (
            isinstance(node, ast.Call)
            and getattr(node.func, "id", getattr(node.func, "attr", None)) == "import_module"
            and node.args
            and isinstance(node.args[0], ast.Constant)
        ):
            names.add(node.args[0].value)
    return names


def import_graph() -> tuple[dict[str, set[str]], dict[str, set[str]]]:
    """(graph of nem's modules: module -> modules of nem it imports, imports of fem_baseline)."""
    modules = _modules()
    graph, foreign = {}, {}
    for name, path in modules.items():
        imported = _imported_names(ast.parse(path.read_text(encoding="utf-8")))
        graph[name] = {m for m in imported if m in modules and m != name}
        foreign[name] = {m for m in imported if m.split(".")[0] == "fem_baseline"}
    return graph, foreign


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_the_cycle_finder_finds_a_cycle():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_the_import_graph_sees_function_level_imports():
    tree = ast.parse("def f():\n    from nem.scene import scene\n    import_module('nem.io')\n")
    assert _imported_names(tree) == {"nem.scene", "nem.scene.scene", "nem.io"}


def test_nem_has_no_import_cycle():
    graph, _ = import_graph()
    assert "nem.scene.scene" in graph["nem.scene"]  # the graph is not empty by mistake
    assert cycles(graph) == []


def test_nothing_in_nem_imports_fem_baseline():
    _, foreign = import_graph()
    assert {name: sorted(found) for name, found in foreign.items() if found} == {}


def test_no_module_hides_in_an_init():
    """A package's ``__init__`` re-exports; its code lives in named modules."""
    for path in (ROOT / "nem").rglob("__init__.py"):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        defined = [n.name for n in tree.body if isinstance(n, ast.FunctionDef | ast.ClassDef)]
        assert set(defined) <= {"__getattr__", "__dir__"}, (path, defined)


def test_are_the_scene_choices_the_implementations_own():
    from nem import choices
    from nem.solver import quadrature

    assert tuple(quadrature._TRIANGLE_RULES) == choices.TRIANGLE_DEGREES
