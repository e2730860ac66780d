"""The package's import graph, built from the source (deferred imports inside functions included,
`if TYPE_CHECKING:` blocks left out, as they never run), has no circle beyond the ones listed in
KNOWN_KNOTS, and those only shrink (issue 25: a house without circles).

An edge A -> B is any import in A of B or of a name defined in B (`from .b import x`; `from . import
b`); a package's own `__init__` is the node of the package name.  A circle is a strongly connected
component of more than one module (Tarjan).  A new circle, or one that grows, fails; a known one
that has shrunk or gone fails too, until KNOWN_KNOTS says so, so that the list follows the code.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: the circles there still are (none since issue 25: the mesh is chosen above the solve, the
#: containers sit below it, the caches live in the solve's workspace)
KNOWN_KNOTS: list[set[str]] = []


def _modules() -> dict[str, Path]:
    out = {}
    for package in ("torchrotor", "surrogate"):
        for path in (ROOT / package).rglob("*.py"):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


class _Imports(ast.NodeVisitor):
    """The project modules one module imports."""

    def __init__(self, module: str, is_package: bool, modules: dict[str, Path]):
        self.module, self.is_package, self.modules, self.found = module, is_package, modules, set()

    def visit_If(self, node: ast.If) -> None:
        test = node.test
        if (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
            isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
        ):
            for child in node.orelse:
                self.visit(child)
            return
        self.generic_visit(node)

    def visit_Import(self, node: ast.Import) -> None:
        for alias in node.names:
            self._add(alias.name)

    def visit_ImportFrom(self, node: ast.ImportFrom) -> None:
        if node.level:
            parts = self.module.split(".") if self.is_package else self.module.split(".")[:-1]
            parts = parts[: len(parts) - (node.level - 1)] + ([node.module] if node.module else [])
            base = ".".join(parts)
        else:
            base = node.module or ""
        for alias in node.names:
            full = f"{base}.{alias.name}"
            self._add(full if full in self.modules else base)

    def _add(self, name: str) -> None:
        while name and name not in self.modules:  # a name inside a module: that module
            name = name.rpartition(".")[0]
        if name and name != self.module:
            self.found.add(name)


def import_graph() -> dict[str, set[str]]:
    modules = _modules()
    graph = {}
    for name, path in modules.items():
        visitor = _Imports(name, path.name == "__init__.py", modules)
        visitor.visit(ast.parse(path.read_text(encoding="utf-8")))
        graph[name] = visitor.found
    return graph


def circles(graph: dict[str, set[str]]) -> list[set[str]]:
    """The strongly connected components of more than one node (Tarjan's algorithm, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[set[str]] = []
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, edges = work[-1]
            for nxt in edges:
                if nxt not in index:
                    index[nxt] = low[nxt] = len(index)
                    stack.append(nxt)
                    on_stack.add(nxt)
                    work.append((nxt, iter(sorted(graph[nxt]))))
                    break
                if nxt in on_stack:
                    low[node] = min(low[node], index[nxt])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    component = set()
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        component.add(member)
                        if member == node:
                            break
                    if len(component) > 1:
                        out.append(component)
    return out


def test_tarjan_finds_the_circles_of_a_known_graph():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a", "d"}, "d": {"e"}, "e": {"d"}, "f": {"a"}}
    assert sorted(map(sorted, circles(graph))) == [["a", "b", "c"], ["d", "e"]]
    assert circles({"a": {"b"}, "b": set()}) == []


def test_the_graph_sees_deferred_imports_and_skips_type_checking_blocks():
    graph = import_graph()
    # `generate` imports the dataset code inside the command (it needs an extra): an edge
    assert "torchrotor.dataset" in graph["torchrotor.cli.dataset_commands"]
    # the modes name their workspace's type only for type checking: no edge
    assert "torchrotor.solve.workspace" not in graph["torchrotor.modes.complex"]


def test_no_circle_beyond_the_known_ones_and_those_only_shrink():
    found = circles(import_graph())
    for circle in found:
        assert any(circle <= knot for knot in KNOWN_KNOTS), f"a new or grown import circle: {sorted(circle)}"
    for knot in KNOWN_KNOTS:
        assert knot in found, (
            f"this known circle has shrunk or gone (update KNOWN_KNOTS): {sorted(knot)};"
            f" found {[sorted(c) for c in found]}"
        )


#: torchrotor's rooms, bottom up: a module imports only from its own room or a lower one
#: (the pipeline of the README's layout drawing; analyses and plots are peers: a result draws
#: itself, a plot reads which peaks are resonances)
LAYERS = [
    {"units", "version", "validation", "quadrature", "progress", "arguments", "plausibility", "sparse_matrix"},
    {"model"},
    {"batch"},
    {"basis"},
    {"substructures"},
    {"assembly"},
    {"reports"},
    {"modes"},
    {"solve"},
    {"analyses", "plots"},
    {"dataset", "testing", "report"},
    {"cli"},
]


def _room(module: str) -> int | None:
    parts = module.split(".")
    if parts[0] != "torchrotor" or len(parts) < 2:
        return None  # the package root (the public API) and surrogate/ are not rooms of the pipeline
    return next(i for i, room in enumerate(LAYERS) if parts[1] in room)


def test_every_module_has_a_room():
    for module in import_graph():
        if module.startswith("torchrotor."):
            assert _room(module) is not None, f"{module}: not in LAYERS"


def test_no_import_runs_up_a_layer():
    upward = [
        (a, b)
        for a, edges in import_graph().items()
        for b in edges
        if _room(a) is not None and _room(b) is not None and _room(b) > _room(a)  # type: ignore[operator]
    ]
    assert not upward, f"imports that run back up a layer: {sorted(upward)}"


def test_nothing_private_is_imported_across_modules():
    """A name with a leading underscore is its module's own: no other module imports it."""
    modules = _modules()
    found = []
    for module, path in modules.items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                found += [f"{module}: {node.module}.{a.name}" for a in node.names if a.name.startswith("_")]
    assert not [f for f in found if not f.endswith("__version__") and ".__future__" not in f], found


def test_the_readme_layout_drawing_matches_the_folders():
    """Every folder and module the README's layout names exists, and every package of torchrotor/ is named."""
    import re

    text = (ROOT / "README.md").read_text()
    drawing = text[text.index("## Layout") :].split("```")[1]
    named = set(re.findall(r"(?<![\w.])([a-z_]+/|[a-z_]+\.py)(?=[\s),])", drawing))
    for name in named:
        where = [ROOT / "torchrotor" / name, ROOT / name]
        assert any(p.exists() for p in where), f"the README's layout names {name}, which does not exist"
    packages = {p.parent.name + "/" for p in (ROOT / "torchrotor").glob("*/__init__.py")}
    assert packages <= named, f"packages the README's layout leaves out: {sorted(packages - named)}"
