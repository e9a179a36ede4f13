"""The shape of the house, checked: imports go one way, the front doors import no other, each name has one home.

The import graph is read from the source (every ``import`` and ``from ... import`` of a dak module,
those inside functions too, but not those under ``if TYPE_CHECKING:``, which never run).
"""

from __future__ import annotations

import ast
from pathlib import Path

import dak

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "dak"
#: the front doors: they parse input and present output, and nothing else of dak imports them
FRONT_DOORS = {"dak.cli", "dak.app", "dak.notebook", "dak.teaching", "dak.__main__"}


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _runtime_nodes(tree: ast.AST):
    """Every node outside ``if TYPE_CHECKING:`` blocks."""
    stack = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            stack.extend(node.orelse)
            continue
        yield node
        stack.extend(ast.iter_child_nodes(node))


def _imports(name: str) -> set[str]:
    """The dak modules ``name`` imports (``from dak.x import y`` is ``dak.x.y`` when that is a module)."""
    found = set()
    for node in _runtime_nodes(ast.parse(MODULES[name].read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.split(".")[0] == "dak"}
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "dak":
            for alias in node.names:
                sub = f"{node.module}.{alias.name}"
                found.add(sub if sub in MODULES else node.module)
    return {m for m in found if m in MODULES and m != name}


GRAPH = {name: _imports(name) for name in MODULES}


def _cycle() -> list[str] | None:
    """One import cycle among the modules, or None (depth-first search)."""
    state: dict[str, int] = {}
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for nxt in sorted(GRAPH[node]):
            if state.get(nxt) == 1:
                return path[path.index(nxt) :] + [nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        state[node] = 2
        path.pop()
        return None

    for start in sorted(GRAPH):
        if start not in state and (found := visit(start)):
            return found
    return None


def test_no_module_imports_in_a_circle():
    assert _cycle() is None, " -> ".join(_cycle() or [])


def test_no_package_imports_in_a_circle():
    """Between subpackages too (dak.report and dak.workflows, say), not only between modules."""

    def package(module: str) -> str:  # a __main__ is a script that runs a front door, a package of its own
        return module if module.endswith("__main__") else ".".join(module.split(".")[:2])

    edges = {(package(a), package(b)) for a, bs in GRAPH.items() for b in bs if package(a) != package(b)}
    edges -= {(a, b) for a, b in edges if a == "dak"}  # the lazy top level names everything
    reach = {p: {b for a, b in edges if a == p} for p in {a for a, _ in edges}}
    changed = True
    while changed:
        changed = False
        for targets in reach.values():
            more = set().union(*(reach.get(t, set()) for t in targets)) - targets
            if more:
                targets |= more
                changed = True
    circular = sorted(p for p, targets in reach.items() if p in targets)
    assert circular == [], circular


def test_no_module_imports_a_front_door():
    importers = {name: sorted(m for m, deps in GRAPH.items() if name in deps) for name in FRONT_DOORS}
    allowed = {"dak.cli": ["dak.__main__"]}
    assert {k: v for k, v in importers.items() if v != allowed.get(k, [])} == {}


#: what a front door may import besides itself: the workflows that do the work, the figures and explorers that
#: show it, the core's public types and errors, and the folders of the checkout (dak.io.config: paths, no reading)
FRONT_DOOR_MAY_IMPORT = ("dak.workflows", "dak.viz", "dak.core", "dak.core.exceptions", "dak.io.config")


def test_the_front_doors_go_through_the_workflows():
    """The command line and every page of the app call dak.workflows; none reads, measures or fits by itself."""
    doors = {m for m in GRAPH if m in ("dak.cli", "dak.__main__") or m.startswith(("dak.app", "dak.cli."))}
    assert {"dak.cli", "dak.app.fit", "dak.app.measure", "dak.app.paper"} <= doors

    def allowed(dep: str) -> bool:
        if dep == "dak.cli" or dep.startswith(("dak.app", "dak.cli.")):
            return True
        if dep == "dak":  # the lazy top level would let everything in: the version alone
            return True
        if dep.startswith("dak.core."):
            return dep in ("dak.core.exceptions", "dak.core._lazy")  # the public names come from dak.core itself
        return any(
            dep == p or (p in ("dak.workflows", "dak.viz") and dep.startswith(p + ".")) for p in FRONT_DOOR_MAY_IMPORT
        )

    doing_the_work = {m: sorted(d for d in GRAPH[m] if not allowed(d)) for m in sorted(doors)}
    assert {m: d for m, d in doing_the_work.items() if d} == {}
    from_top = {
        m: sorted(a.name for node in ast.walk(ast.parse(MODULES[m].read_text())) if isinstance(node, ast.ImportFrom)
                  and node.module == "dak" for a in node.names)
        for m in doors
    }  # fmt: skip
    assert {m: n for m, n in from_top.items() if set(n) - {"__version__"}} == {}


def test_measuring_does_not_import_the_renderers_of_its_test_pictures():
    """dak.vision measures; dak.examples draws the synthetic photographs and videos: nothing may lean on the drawing."""
    leaning = {m: sorted(d for d in deps if d.startswith("dak.examples")) for m, deps in GRAPH.items()}
    assert {
        m: d for m, d in leaning.items() if m.startswith(("dak.vision", "dak.io", "dak.stats", "dak.core")) and d
    } == {}


def test_the_core_imports_nothing_else_of_dak():
    """The model a control loop loads needs numpy alone."""
    outside = {m: sorted(d for d in deps if not d.startswith("dak.core") and d != "dak") for m, deps in GRAPH.items()}
    assert {m: d for m, d in outside.items() if m.startswith("dak.core") and d} == {}


def test_every_public_function_and_class_has_one_home():
    """No two modules define the same public name (a helper written twice, or two different functions of one name)."""
    homes: dict[str, list[str]] = {}
    for name, path in MODULES.items():
        for node in ast.parse(path.read_text()).body:
            if isinstance(node, (ast.FunctionDef, ast.ClassDef)) and not node.name.startswith("_"):
                homes.setdefault(node.name, []).append(name)
    twice = {n: m for n, m in homes.items() if len(m) > 1 and n != "main"}  # main: each front door's entry point
    assert twice == {}


def test_subpackages_are_the_folders_and_modules_of_the_package():
    """``dak.SUBPACKAGES`` is checked against the files, not against itself."""
    on_disk = {p.stem for p in PACKAGE.glob("*.py") if not p.stem.startswith("_")}
    on_disk |= {p.parent.name for p in PACKAGE.glob("*/__init__.py") if not p.parent.name.startswith("_")}
    assert sorted(dak.SUBPACKAGES) == sorted(on_disk)


def _report_notebook_cells() -> dict[str, list[str]]:
    """The code cells of the report's notebooks (``notebooks/*.ipynb``; the teaching notebooks' exercises are to
    write functions, and the app's pages only call one)."""
    import json

    return {
        path.name: ["".join(c["source"]) for c in json.loads(path.read_text())["cells"] if c["cell_type"] == "code"]
        for path in sorted((ROOT / "notebooks").glob("*.ipynb"))
    }


def _statements(tree: ast.AST) -> int:
    """How much a cell does: its statements, nested ones too (a sentence printed, or a text shown, is one)."""
    return sum(isinstance(node, ast.stmt) for node in ast.walk(tree))


def test_the_report_notebooks_narrate_and_the_library_computes():
    """A notebook loads, calls, shows and says: it defines no function or class, imports only public names of dak,
    and its longest cell, in statements, is the one that imports (the computation lives in tested functions)."""
    problems = []
    for name, cells in _report_notebook_cells().items():
        longest_import = longest_other = 0
        for src in cells:
            if src.startswith("# Parameters"):  # papermill's parameters cell: the report's inputs, None by default
                continue
            tree = ast.parse(src)
            for node in ast.walk(tree):
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Lambda)):
                    problems.append(f"{name}: defines {getattr(node, 'name', 'a lambda')}")
                if isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] == "dak":
                    private = [a.name for a in node.names if a.name.startswith("_")]
                    if private or any(part.startswith("_") for part in node.module.split(".")):
                        problems.append(f"{name}: imports a private name from {node.module}")
            lines = _statements(tree)
            if any(isinstance(n, (ast.Import, ast.ImportFrom)) for n in tree.body):
                longest_import = max(longest_import, lines)
            else:
                longest_other = max(longest_other, lines)
        if longest_other > longest_import:
            problems.append(f"{name}: a cell of {longest_other} statements, more than its imports' ({longest_import})")
    assert not problems, problems
