"""The plugin contract: what each configurable piece must provide, as ``typing.Protocol`` s.

A component satisfies its contract when it has the Protocol's members and its methods take the
Protocol's parameters by the same names in the same order (:func:`conforms`; a bare ``isinstance`` only
checks that the members exist). The runner refuses a method stage that does not conform before any work;
``tests/test_contracts.py`` checks every component a config builds, and ``tests/test_conformance.py`` runs
every option of every config group end to end on a tiny pair. This module imports nothing of ours at run
time, so any module may use it.

| piece | Protocol | YAML (``_target_``) | example |
|---|---|---|---|
| basis builder | :class:`BasisBuilder`: ``k``, ``params()``, ``compute(mesh) -> Basis`` | ``conf/basis/`` | ``bases/elastic.py`` |
| initializer | :class:`Initializer`: ``(pair, basis1, basis2) -> Correspondence`` | ``conf/init/`` | ``methods/init/landmarks.py`` |
| refiner | :class:`Refiner`: ``(start, basis1, basis2) -> Correspondence`` | ``conf/refiner/`` | ``methods/refine/zoomout.py`` |
| whole method (a baseline) | an :class:`Initializer` that needs no start, in a one-stage method | ``conf/method/`` | ``methods/smooth_shells/`` |
| geodesic backend (the judge) | :class:`GeodesicBackend`: ``name``, ``distances(mesh, sources)`` | ``conf/geodesics/`` | ``evaluation/geodesics.py`` |
| dataset | :class:`Dataset`: ``pair_names()``, ``validate(names)``, ``load_pair(name)``, ``input_files(name)`` | ``conf/dataset/`` | ``datasets/folder.py`` |

**Adding one** is one module (or package) and one YAML whose ``_target_`` names it; nothing is registered
elsewhere. A config folder of your own works too: ``hydra.searchpath=[file:///path/to/conf]``.

**Errors.** Bad input (sizes that do not match, indices out of range, a k the mesh cannot hold, missing
pair annotations) raises a ``ValueError`` subclass whose message is one line naming what is wrong; the
runner reports it for that pair (or before any work, for what the config alone decides).

A refiner with ``reads_pair = True`` is also given the pair's inputs (``pair=``); a component with a
``needs`` tuple (``"landmarks"``, ``"initial_map"``, ``"ground_truth"``) has it checked on every selected
pair before work; a dataclass field named ``cache`` receives the run's basis cache.
"""

from __future__ import annotations

import inspect
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

if TYPE_CHECKING:  # pragma: no cover
    import numpy as np

    from elastic_bench.core.basis import Basis
    from elastic_bench.core.correspondence import Correspondence, PairInputs
    from elastic_bench.core.mesh import Mesh
    from elastic_bench.datasets.base import LoadedPair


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


@runtime_checkable
class Dataset(Protocol):
    def pair_names(self) -> list[str]: ...

    def validate(self, names) -> None: ...

    def load_pair(self, name: str) -> LoadedPair: ...

    def input_files(self, name: str) -> list: ...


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
