"""What each configurable piece must provide, as ``typing.Protocol`` s (runtime-checkable).

A component satisfies its contract when it has the Protocol's members, and its methods take the
Protocol's parameters by the same names in the same order (:func:`conforms`; a bare ``isinstance``
only checks that the members exist). ``tests/test_contracts.py`` checks every component that a config
in ``conf/`` builds. This module imports nothing of ours at run time (the types are for readers and
type checkers), so any module may use it without adding to the import graph.

- :class:`BasisBuilder`: ``compute(mesh) -> Basis`` (``elastic_bench/bases``); ``params()`` keys the
  basis cache, ``k`` is the number of functions.
- :class:`Initializer`: the first stage of a method, ``(pair, basis1, basis2) -> Correspondence``.
- :class:`Refiner`: a later stage, ``(start, basis1, basis2) -> Correspondence``.
- :class:`Converter`: vertex map <-> functional map in one pair of bases (``convert.make_converter``).
- :class:`GeodesicBackend`: the judge, ``distances(mesh, sources)`` -> (len(sources), n_vertices).
"""

from __future__ import annotations

import inspect
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

if TYPE_CHECKING:  # pragma: no cover
    import numpy as np

    from elastic_bench.core.basis import Basis
    from elastic_bench.core.correspondence import Correspondence, PairInputs
    from elastic_bench.core.mesh import Mesh


@runtime_checkable
class BasisBuilder(Protocol):
    k: int

    def params(self) -> dict: ...

    def compute(self, mesh: Mesh) -> Basis: ...


@runtime_checkable
class Initializer(Protocol):
    def __call__(self, pair: PairInputs, basis1: Basis, basis2: Basis) -> Correspondence: ...


@runtime_checkable
class Refiner(Protocol):
    def __call__(self, start: Correspondence, basis1: Basis, basis2: Basis) -> Correspondence: ...


@runtime_checkable
class Converter(Protocol):
    def fmap(self, p2p: np.ndarray, k: int) -> np.ndarray: ...

    def vertex_map(self, fmap: np.ndarray) -> np.ndarray: ...

    def embeddings(self, fmap: np.ndarray) -> Any: ...

    def to_basis(self, fmap: np.ndarray) -> np.ndarray: ...

    def from_basis(self, fmap: np.ndarray) -> np.ndarray: ...


@runtime_checkable
class GeodesicBackend(Protocol):
    name: str

    def distances(self, mesh: Mesh, sources) -> np.ndarray: ...


def _parameters(function) -> list[str]:
    return [p.name for p in inspect.signature(function).parameters.values()
            if p.name != "self" and p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]


def violations(component, protocol: type) -> list[str]:
    """Why ``component`` does not satisfy ``protocol`` (empty when it does): missing members, or
    methods whose positional parameters differ from the Protocol's."""
    members = [name for name, value in vars(protocol).items() if inspect.isfunction(value)
               and (not name.startswith("_") or name == "__call__")] + list(vars(protocol).get("__annotations__", {}))
    problems = []
    for name in sorted(set(members)):
        if not hasattr(component, name):
            problems.append(f"{type(component).__name__} has no {name!r}")
            continue
        wanted = getattr(protocol, name, None)
        if callable(wanted) and inspect.isfunction(wanted):
            have = getattr(type(component), name, None)
            if not callable(have):
                problems.append(f"{type(component).__name__}.{name} is not a method")
            elif _parameters(have)[: len(_parameters(wanted))] != _parameters(wanted):
                problems.append(f"{type(component).__name__}.{name}{tuple(_parameters(have))} should take {tuple(_parameters(wanted))}")
    return problems


def conforms(component, protocol: type) -> bool:
    """``isinstance(component, protocol)`` and its methods take the Protocol's parameters."""
    return isinstance(component, protocol) and not violations(component, protocol)
