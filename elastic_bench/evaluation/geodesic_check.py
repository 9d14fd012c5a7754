"""How far to trust a geodesic backend on a given mesh: its deviation from exact polyhedral distances.

:func:`deviation` compares a backend's rows with exact rows (MMP, :class:`ExactGeodesics`) at a few
sources: the relative L1 deviation ``sum |d - d_exact| / sum d_exact`` over the vertices both reach,
and the smallest distance returned (a negative one is a fault on its own). :class:`SelfCheck` runs it
on every target mesh of a run at fixed sources, caches the result with the mesh (content digest plus
backend name), and warns, or raises under ``strict``, above ``bound``. Runs report the figure in the
``geodesic_deviation`` column of ``results.csv``. :meth:`SelfCheck.judge` is what a run scores with: the
configured backend where it passes, exact geodesics where it is measured above the bound (never a backend
known to be off), and under ``strict`` an error instead.
"""

from __future__ import annotations

import json
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.sparse.csgraph import dijkstra

from elastic_bench.evaluation.geodesics import ExactGeodesics, GeodesicCache
from elastic_bench.core.io import write_atomically
from elastic_bench.core.mesh import Mesh


class GeodesicCheckError(ValueError):
    """A geodesic backend deviates from exact distances by more than the bound (strict self-check)."""


class GeodesicCheckWarning(UserWarning):
    """A geodesic backend deviates from exact distances by more than the bound."""


@dataclass(frozen=True)
class Deviation:
    """A backend against exact distances on one mesh at ``sources``."""

    relative_l1: float
    min_distance: float
    sources: tuple[int, ...]

    @property
    def ok_sign(self) -> bool:
        return self.min_distance >= 0.0


def check_sources(mesh: Mesh, count: int) -> np.ndarray:
    """``count`` fixed vertices spread over the mesh: vertex 0, then farthest points along the edges."""
    chosen = [0]
    nearest = dijkstra(mesh.adjacency, directed=False, indices=0)
    for _ in range(1, min(count, mesh.n_vertices)):
        finite = np.where(np.isfinite(nearest), nearest, -1.0)
        chosen.append(int(np.argmax(finite)))
        nearest = np.minimum(nearest, dijkstra(mesh.adjacency, directed=False, indices=chosen[-1]))
    return np.array(chosen, dtype=np.int64)


def deviation(backend, mesh: Mesh, sources, exact_rows: np.ndarray | None = None) -> Deviation:
    """The relative L1 deviation of ``backend`` from exact geodesics at ``sources`` on ``mesh``."""
    sources = np.asarray(sources, dtype=np.int64)
    exact = exact_rows if exact_rows is not None else ExactGeodesics().distances(mesh, sources)
    rows = backend.distances(mesh, sources)
    both = np.isfinite(exact) & np.isfinite(rows)
    rel = float(np.abs(rows[both] - exact[both]).sum() / max(np.abs(exact[both]).sum(), np.finfo(float).tiny))
    return Deviation(rel, float(rows[both].min()), tuple(sources.tolist()))


@dataclass(frozen=True)
class SelfCheck:
    """Per-mesh check of the run's judge against exact geodesics at ``sources`` fixed vertices.

    ``sources=0`` switches it off (the column reads NaN). Results are cached under ``root`` (when given)
    as ``<GeodesicCache key of mesh and backend>-<sources>.json``."""

    sources: int = 3
    bound: float = 0.03
    strict: bool = False

    def __post_init__(self):
        if not (isinstance(self.sources, int) and self.sources >= 0):
            raise GeodesicCheckError(f"self_check.sources must be a non-negative integer, got {self.sources!r}")
        if not self.bound > 0:
            raise GeodesicCheckError(f"self_check.bound must be positive, got {self.bound!r}")

    def __call__(self, backend, mesh: Mesh, root: Path | None = None) -> float:
        """The deviation of ``backend`` on ``mesh`` (0 for the exact backend itself); warns or raises above the bound."""
        found = self.measure(backend, mesh, root)
        if found is None:
            return float("nan") if self.sources == 0 else 0.0
        if self.fails(found):
            message = self.message(backend, mesh, found)
            if self.strict:
                raise GeodesicCheckError(message)
            warnings.warn(message, GeodesicCheckWarning, stacklevel=2)
        return found.relative_l1

    def measure(self, backend, mesh: Mesh, root: Path | None = None) -> Deviation | None:
        """The backend against exact geodesics on ``mesh`` (cached under ``root``); None when not measured
        (``sources=0``, or the backend is the exact one)."""
        if self.sources == 0 or isinstance(backend, ExactGeodesics):
            return None
        return self._measure(backend, mesh, root)

    def fails(self, found: Deviation) -> bool:
        return found.relative_l1 > self.bound or not found.ok_sign

    def message(self, backend, mesh: Mesh, found: Deviation) -> str:
        return (f"{mesh.name}: geodesics {backend.name} deviate from exact by {found.relative_l1:.1%} "
                f"(bound {self.bound * 100:g}%; smallest distance {found.min_distance:.3g}) at sources {list(found.sources)}")

    def judge(self, backend, mesh: Mesh, root: Path | None = None):
        """``(judge, deviation, note)`` for scoring maps onto ``mesh``: ``backend`` where it passes (or is not
        checked); where it is measured above the bound, exact geodesics (:class:`ExactGeodesics`) with a note
        saying why (a warning too), or :class:`GeodesicCheckError` under ``strict``. ``deviation`` is the
        configured backend's (NaN when not measured, 0 for the exact backend)."""
        found = self.measure(backend, mesh, root)
        if found is None:
            return backend, (float("nan") if self.sources == 0 else 0.0), ""
        if not self.fails(found):
            return backend, found.relative_l1, ""
        message = self.message(backend, mesh, found)
        if self.strict:
            raise GeodesicCheckError(message)
        warnings.warn(f"{message}; scoring this target with exact geodesics instead", GeodesicCheckWarning, stacklevel=2)
        note = (f"exact: {backend.name} was {found.relative_l1:.1%} off exact geodesics on this target "
                f"(bound {self.bound * 100:g}%)")
        return ExactGeodesics(), found.relative_l1, note

    def _measure(self, backend, mesh: Mesh, root: Path | None) -> Deviation:
        path = None
        if root is not None:
            path = Path(root) / f"{GeodesicCache.key(backend, mesh)}-{self.sources}.json"
            try:
                stored = json.loads(path.read_text())
                return Deviation(float(stored["relative_l1"]), float(stored["min_distance"]), tuple(stored["sources"]))
            except (OSError, ValueError, TypeError, KeyError):
                pass  # absent or unreadable: measure again
        found = deviation(backend, mesh, check_sources(mesh, self.sources))
        if path is not None:
            text = json.dumps({"relative_l1": found.relative_l1, "min_distance": found.min_distance, "sources": list(found.sources)})
            try:
                write_atomically(path, lambda fh: fh.write(text.encode()))
            except OSError as exc:
                warnings.warn(f"could not cache the geodesic self-check in {path.parent}: {exc}", stacklevel=2)
        return found



def sliver_sphere(subdivisions: int = 4, push: float = 0.99, seed: int = 0) -> Mesh:
    """An icosphere with slivers: for a random set of triangles that share no vertex, one corner is moved
    ``push`` of the way towards the midpoint of its opposite edge. With the defaults, 15% of the
    triangles have an angle above 150 degrees; the cotan heat method deviates by 6% from exact there."""
    import trimesh

    sphere = trimesh.creation.icosphere(subdivisions=subdivisions)
    vertices, faces = np.array(sphere.vertices), np.asarray(sphere.faces)
    rng = np.random.default_rng(seed)
    moved = np.zeros(len(vertices), dtype=bool)
    for f in rng.permutation(len(faces)):
        a, b, c = np.roll(faces[f], -rng.integers(3))
        if not moved[[a, b, c]].any():
            vertices[a] += push * ((vertices[b] + vertices[c]) / 2 - vertices[a])
            moved[[a, b, c]] = True
    return Mesh(vertices, faces, f"sliver_sphere({subdivisions}, push={push:g})")
