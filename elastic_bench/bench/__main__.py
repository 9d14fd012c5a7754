"""Dispatch ``python -m elastic_bench.bench <name> ...`` to ``elastic_bench.bench.<name>.main``; ``--help``
(or no name) lists the benches with one line each, from their docstrings (read, not imported)."""

import ast
import importlib
import pkgutil
import sys
from pathlib import Path

import elastic_bench.bench as package
from elastic_bench.core.io import summary_line

USAGE = "usage: python -m elastic_bench.bench NAME [options]   (python -m elastic_bench.bench NAME --help: its options)"


def available() -> list[str]:
    return sorted(m.name for m in pkgutil.iter_modules(package.__path__) if not m.name.startswith("_"))


def describe(name: str) -> str:
    """The first sentence of bench ``name``'s docstring, in plain text."""
    path = Path(package.__file__).parent / f"{name}.py"
    try:
        return summary_line(ast.get_docstring(ast.parse(path.read_text())))
    except (OSError, SyntaxError):
        return ""


def listing() -> str:
    names = available()
    width = max(map(len, names))
    return "\n".join([USAGE, "", "benches:", *(f"  {n:<{width}}  {describe(n)}" for n in names)])


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] in ("-h", "--help"):
        print(listing())
        return 0
    if not argv or argv[0] not in available():
        if argv:
            print(f"python -m elastic_bench.bench: unknown bench {argv[0]!r}", file=sys.stderr)
        print(listing(), file=sys.stderr)
        return 2
    return importlib.import_module(f"elastic_bench.bench.{argv[0]}").main(argv[1:]) or 0


if __name__ == "__main__":
    sys.exit(main())
