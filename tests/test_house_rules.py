"""Rules of the house for imports (from the source, see ``tests/import_graph.py``, which also prints
the whole graph and its height): the packages are layers, and no module reaches up.

    core  <-  bases, evaluation, datasets, viz, learned  <-  methods  <-  app  <-  publish  <-  bench

A package may import its own modules and any lower layer; packages of one layer do not import each other.
``elastic_bench.contracts`` (the plugin Protocols) imports nothing of ours at run time."""

import pytest

from tests.import_graph import graph, longest_chain

P = "elastic_bench."
LAYERS = [["core"], ["bases", "evaluation", "datasets", "viz", "learned"], ["methods"], ["app"], ["publish"], ["bench"]]
LAYER = {package: level for level, packages in enumerate(LAYERS) for package in packages}


def package_of(module: str) -> str | None:
    """The top-level package of one of our modules (``elastic_bench.methods.rhm.energy`` -> ``methods``)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in LAYER else None


@pytest.fixture(scope="module")
def edges():
    return graph()


def test_every_module_lives_in_a_layer(edges):
    loose = sorted(m for m in edges if package_of(m) is None and m not in ("elastic_bench", P + "contracts"))
    assert not loose, f"modules outside the layered packages: {loose}"


def test_no_import_reaches_up_or_sideways(edges):
    broken = []
    for module, deps in edges.items():
        here = package_of(module)
        for dep in deps:
            there = package_of(dep)
            if here is None or there is None or here == there:
                continue
            if LAYER[there] >= LAYER[here]:
                broken.append(f"{module} -> {dep} ({'up' if LAYER[there] > LAYER[here] else 'sideways'})")
    assert not broken, "imports against the layers: " + ", ".join(sorted(broken))


def test_contracts_and_the_lowest_modules_import_nothing_of_ours(edges):
    for module in (P + "contracts", P + "core.mesh", P + "core.validation"):
        assert module in edges, module
        assert not [d for d in edges[module] if d != "elastic_bench"], (module, edges[module])


def test_the_graph_has_no_cycles_and_is_reported(edges):
    chain = longest_chain(edges)  # raises on an import cycle
    # publish.figures -> app.merge -> app.runner -> methods.init -> ... -> core.basis: 9 today, with the
    # re-exporting package of the initializers one of them
    assert 2 <= len(chain) <= 10


def test_no_folder_is_a_flat_heap():
    """A package holds at most about 15 modules (the datasets and their loaders excepted, one per dataset)."""
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent / "elastic_bench"
    sizes = {str(d.relative_to(root.parent)): len([p for p in d.glob("*.py") if p.name != "__init__.py"])
             for d in [root, *[p.parent for p in root.rglob("__init__.py")]]}
    big = {d: n for d, n in sizes.items() if n > 15 and not d.endswith("datasets")}
    assert not big, big


def test_every_module_imports():
    """A module whose imports name something that moved fails here, not when a user first runs it."""
    import importlib
    import pkgutil

    import elastic_bench

    names = [m.name for m in pkgutil.walk_packages(elastic_bench.__path__, "elastic_bench.")
             if not m.name.startswith("elastic_bench._conf")]
    failed = {}
    for name in names:
        try:
            importlib.import_module(name)
        except Exception as exc:  # report every broken module at once
            failed[name] = f"{type(exc).__name__}: {exc}"
    assert not failed, failed
