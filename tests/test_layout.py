"""The tree reads like the architecture: imports run one way through the packages, with no
cycle; the CLI libraries stay in the CLI; SQL stays in the SQLite backend; files and packages
stay small enough to read in one sitting."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent / "pmk_cli"
# The packages in the order data flows through them: each may import only those before it.
LAYERS = ["errors", "results", "bounds", "commits", "storage", "reasoning", "situation", "kinematics", "world", "perception", "lab", "explain", "planning",
          "picture", "assertion", "service", "cli"]
SHARED = {"errors", "results", "bounds", "commits"}  # the vocabulary every floor speaks; they import nothing of pmk


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(ROOT.rglob("*.py")):
        parts = path.relative_to(ROOT.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


def _imports(path: Path) -> set[str]:
    """Every pmk_cli module a file imports, at module level or inside a function."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("pmk_cli"):
            found.add(node.module)
            found.update(f"{node.module}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.startswith("pmk_cli"))
    return found


MODULES = _modules()
GRAPH = {name: {m for m in _imports(path) if m in MODULES and m != name} for name, path in MODULES.items()}


def _layer(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else None


def test_imports_run_one_way():
    wrong = []
    for name, deps in GRAPH.items():
        mine = _layer(name)
        if mine is None or mine == "__main__":  # pmk_cli itself; `python -m pmk_cli`
            continue
        if mine not in LAYERS:
            wrong.append(f"{name}: package {mine} is not in LAYERS")
            continue
        for dep in deps:
            theirs = _layer(dep)
            if theirs is None or theirs == mine:
                continue
            if theirs not in LAYERS or LAYERS.index(theirs) > LAYERS.index(mine) or (mine in SHARED):
                wrong.append(f"{name} imports {dep}")
    assert not wrong, "imports that run upward:\n" + "\n".join(sorted(wrong))


def test_the_import_graph_has_no_cycle():
    state: dict[str, int] = {}  # 1 on the path, 2 done
    path: list[str] = []

    def visit(node: str) -> None:
        state[node] = 1
        path.append(node)
        for dep in sorted(GRAPH[node]):
            if state.get(dep) == 1:
                pytest.fail("import cycle: " + " -> ".join(path[path.index(dep):] + [dep]))
            if dep not in state:
                visit(dep)
        path.pop()
        state[node] = 2

    for node in sorted(GRAPH):
        if node not in state:
            visit(node)


def test_cli_libraries_only_under_the_cli():
    wrong = []
    for name, path in MODULES.items():
        if _layer(name) == "cli":
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module] if isinstance(node, ast.ImportFrom) and node.module else []
            wrong += [f"{name} imports {n}" for n in names if n.split(".")[0] in ("typer", "rich", "click")]
    assert not wrong


def test_sql_only_in_the_sqlite_backend():
    # remote: a server KB is the SQLite backend on an in-memory copy of the server's private graph
    allowed = {"pmk_cli.storage.sqlite", "pmk_cli.storage.packed", "pmk_cli.storage.episodes", "pmk_cli.storage.remote.store",
               "pmk_cli.storage.remote.parts", "pmk_cli.storage.remote.replica"}  # the in-memory copy and its cache
    wrong = []
    for name, path in MODULES.items():
        tree = ast.parse(path.read_text())
        uses = any(isinstance(n, ast.Import) and any(a.name == "sqlite3" for a in n.names) for n in ast.walk(tree)) or \
            any(isinstance(n, ast.Attribute) and n.attr in ("execute", "executemany", "conn") for n in ast.walk(tree))
        if uses and name not in allowed:
            wrong.append(name)
    assert not wrong, f"SQL outside the SQLite backend: {wrong}"


def test_files_and_packages_stay_readable():
    long = [f"{name}: {n} lines" for name, path in MODULES.items() if (n := len(path.read_text().splitlines())) > 500]
    assert not long
    sizes: dict[Path, int] = {}
    for path in MODULES.values():
        if path.name != "__init__.py":
            sizes[path.parent] = sizes.get(path.parent, 0) + 1
    assert not {str(p): n for p, n in sizes.items() if n > 12}


def test_every_package_says_what_it_holds_and_may_import():
    for path in ROOT.rglob("__init__.py"):
        doc = ast.get_docstring(ast.parse(path.read_text()))
        assert doc, f"{path} has no docstring"
        if path.parent != ROOT and path.parent.parent == ROOT:
            assert "Imports:" in doc, f"{path}: say what the package may import"


def test_every_package_is_installed():
    """pyproject.toml lists the packages: one left out works in an editable install and is
    missing from a real one (`pip install .`, as CI and users do)."""
    import tomllib

    listed = set(tomllib.loads((ROOT.parent / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {".".join(p.parent.relative_to(ROOT.parent).parts) for p in ROOT.rglob("__init__.py") if "__pycache__" not in p.parts}
    assert not found - listed, f"add to [tool.setuptools] packages: {sorted(found - listed)}"
