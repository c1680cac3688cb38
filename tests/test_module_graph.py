"""The project's modules import one another without a circle, function-level imports included.

Every ``.py`` under sim/, iceship_env/ and agents/ is parsed with ``ast``; each import
statement, at any depth (inside functions and methods too), is an edge from its module to
the project module it names: ``from pkg import name`` names the submodule ``pkg.name`` when
there is one, else ``pkg``; relative imports are resolved against the importing module's
package. The graph must have no cycle. Nor does any of these modules call
``matplotlib.use``: the library draws on ``Figure`` objects and leaves the backend alone.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("sim", "iceship_env", "agents")


def project_modules(root: Path, packages: tuple[str, ...]) -> dict[str, Path]:
    """Dotted module name -> source file, for every ``.py`` under the packages."""
    mods = {}
    for pkg in packages:
        for f in sorted((root / pkg).rglob("*.py")):
            rel = f.relative_to(root).with_suffix("")
            parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
            mods[".".join(parts)] = f
    return mods


def _project_module(name: str, mods: dict[str, Path]) -> str | None:
    """The longest prefix of the dotted ``name`` that is a project module, or None."""
    while name and name not in mods:
        name = name.rpartition(".")[0]
    return name or None


def imports_of(module: str, path: Path, mods: dict[str, Path]) -> set[str]:
    """The project modules that ``module`` (source ``path``) imports anywhere in its code."""
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
        targets: list[str | None] = []
        if isinstance(node, ast.Import):
            targets = [_project_module(a.name, mods) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                up = package.split(".")
                up = up[: len(up) - (node.level - 1)]
                base = ".".join(up + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            for a in node.names:
                sub = f"{base}.{a.name}"
                targets.append(sub if sub in mods else _project_module(base, mods))
        out.update(t for t in targets if t is not None and t != module)
    return out


def import_graph(root: Path, packages: tuple[str, ...] = PACKAGES) -> dict[str, set[str]]:
    """Module -> the project modules it imports."""
    mods = project_modules(root, packages)
    return {m: imports_of(m, p, mods) for m, p in mods.items()}


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of the graph as a path [a, b, ..., a], or None (depth-first search)."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(v: str) -> list[str] | None:
        state[v] = 1
        path.append(v)
        for w in sorted(graph.get(v, ())):
            if state.get(w) == 1:
                return path[path.index(w) :] + [w]
            if w not in state:
                found = visit(w)
                if found:
                    return found
        state[v] = 2
        path.pop()
        return None

    for v in sorted(graph):
        if v not in state:
            found = visit(v)
            if found:
                return found
    return None


def test_no_import_cycle():
    graph = import_graph(ROOT)
    assert len(graph) > 40 and "sim.step.driver" in graph["sim.study.paper"]
    cycle = find_cycle(graph)
    assert cycle is None, "import circle: " + " -> ".join(cycle)


def test_the_graph_sees_function_level_and_relative_imports(tmp_path):
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from .sub import b\n")
    (pkg / "sub" / "b.py").write_text("def f():\n    from ..a import x\n    return x\n")
    (pkg / "sub" / "c.py").write_text("import pkg.a\nfrom . import b\nfrom pkg import sub\n")
    graph = import_graph(tmp_path, ("pkg",))
    assert graph["pkg.a"] == {"pkg.sub.b"}
    assert graph["pkg.sub.b"] == {"pkg.a"}
    assert graph["pkg.sub.c"] == {"pkg.a", "pkg.sub.b", "pkg.sub"}
    assert find_cycle(graph) == ["pkg.a", "pkg.sub.b", "pkg.a"]
    assert find_cycle({"x": {"y"}, "y": set()}) is None


def matplotlib_use_lines(source: str) -> list[int]:
    """Lines that call ``matplotlib.use`` (under any alias, or imported by name)."""
    tree = ast.parse(source)
    aliases = {"matplotlib"}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            aliases |= {a.asname or a.name for a in node.names if a.name == "matplotlib"}
    lines = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module == "matplotlib":
            lines += [node.lineno for a in node.names if a.name == "use"]
        elif (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Attribute)
            and node.func.attr == "use"
            and isinstance(node.func.value, ast.Name)
            and node.func.value.id in aliases
        ):
            lines.append(node.lineno)
    return lines


def test_no_module_switches_the_matplotlib_backend():
    found = [
        f"{path.relative_to(ROOT)}:{line}"
        for path in project_modules(ROOT, PACKAGES).values()
        for line in matplotlib_use_lines(path.read_text(encoding="utf-8"))
    ]
    assert not found, f"matplotlib.use called in {found}: draw on a Figure instead"


def test_the_matplotlib_use_finder():
    assert matplotlib_use_lines("import matplotlib\nmatplotlib.use('Agg')\n") == [2]
    assert matplotlib_use_lines("import matplotlib as mpl\n\ndef f():\n    mpl.use('Agg')\n") == [4]
    assert matplotlib_use_lines("from matplotlib import use\n") == [1]
    assert matplotlib_use_lines("from matplotlib.figure import Figure\nFigure().use = 1\n") == []
