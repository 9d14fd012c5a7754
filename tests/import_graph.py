"""The import graph of our modules, from their source (AST: every import, lazy ones inside functions
included, those under ``if TYPE_CHECKING:`` left out as they never run): ``python tests/import_graph.py
[PACKAGE_DIR]`` prints each module with the modules of ours it imports, then the height (the number of
modules on the longest chain of imports) and that chain."""

from __future__ import annotations

import ast
import sys
from functools import cache
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "elastic_bench"


def module_name(path: Path, package: Path = PACKAGE) -> str:
    parts = path.relative_to(package.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules(package: Path = PACKAGE) -> dict[str, Path]:
    return {module_name(p, package): p for p in sorted(package.rglob("*.py"))}


def _runtime_nodes(tree: ast.AST):
    """Every node of ``tree`` except the bodies of ``if TYPE_CHECKING:`` blocks."""
    stack = [tree]
    while stack:
        node = stack.pop()
        yield node
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            stack.extend(node.orelse)
            continue
        stack.extend(ast.iter_child_nodes(node))


def _resolve(name: str, known: dict[str, Path]) -> str | None:
    """The module of ours that ``name`` (a module, or a name inside one) is, or ``None``."""
    while name and name not in known:
        name = name.rpartition(".")[0]
    return name or None


def imports(path: Path, known: dict[str, Path], package_dir: Path = PACKAGE) -> set[str]:
    here = module_name(path, package_dir)
    package = here if path.name == "__init__.py" else here.rpartition(".")[0]
    found = set()
    for node in _runtime_nodes(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1] + ([base] if base else []))
            names = [f"{base}.{a.name}" for a in node.names] + [base]
            names = [n for n in names if n.split(".")[0] == "elastic_bench"]
            # ``from pkg import sub``: the submodule if there is one, else the package itself
            names = [n if n in known else base for n in names[:-1]] or [base]
        else:
            continue
        found |= {m for m in (_resolve(n, known) for n in names if n.startswith("elastic_bench")) if m and m != here}
    return found


def graph(package: Path = PACKAGE) -> dict[str, set[str]]:
    known = modules(package)
    return {name: imports(path, known, package) for name, path in known.items()}


def longest_chain(edges: dict[str, set[str]]) -> list[str]:
    """The longest chain of imports (modules, importer first); an import cycle is reported as an error."""

    @cache
    def chain(name: str, stack: frozenset = frozenset()) -> tuple[str, ...]:
        if name in stack:
            raise ValueError(f"import cycle through {name}")
        below = [chain(d, stack | {name}) for d in sorted(edges.get(name, ()))]
        return (name, *max(below, key=len, default=()))

    return list(max((chain(n) for n in sorted(edges)), key=len))


def short(name: str) -> str:
    return name.removeprefix("elastic_bench.") or name


def report(edges: dict[str, set[str]] | None = None) -> str:
    edges = graph() if edges is None else edges
    lines = [f"{short(m)} -> {', '.join(sorted(map(short, deps))) or '-'}" for m, deps in sorted(edges.items())]
    top = longest_chain(edges)
    return "\n".join([*lines, "", f"height: {len(top)} ({' -> '.join(map(short, top))})"])


if __name__ == "__main__":
    print(report(graph(Path(sys.argv[1]).resolve()) if len(sys.argv) > 1 else None))
    sys.exit(0)
