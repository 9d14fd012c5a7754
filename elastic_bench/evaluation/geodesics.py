"""Geodesic distances on triangle meshes, computed only where they are needed.

Backends (small frozen classes configured by constructor arguments; each has ``name`` and
``distances(mesh, sources) -> (len(sources), n)``):

- :class:`ExactGeodesics`: exact polyhedral distances (MMP as implemented by Kirsanov, via pygeodesic).
- :class:`HeatGeodesics`: the heat method (Crane et al. 2013) on the intrinsic Delaunay triangulation,
  batched: one factorization of each system per mesh and multi-right-hand-side solves for a block of
  sources at a time. The default judge; :mod:`elastic_bench.evaluation.geodesic_check` measures it against exact.
- :class:`FastMarchingGeodesics`: fast marching on the triangle mesh (potpourri3d / geometry-central).
- :class:`DijkstraGeodesics`: shortest paths along mesh edges (what the paper's authors used; it
  overestimates, the more so the less regular the mesh).

:func:`pair_distances` asks a backend for the distance between given vertex pairs only: rows at the
second vertex of each pair (the ground-truth side, so that a map's score never depends on the other
maps in the run), in blocks of bounded size, never an n x n matrix. :class:`GeodesicCache` keeps rows per
shape (in memory, optionally on disk) so that repeated evaluations on a shape are look-ups.

Vertices in another connected component than the source are at distance ``inf`` for every backend.
"""

from __future__ import annotations

import re
import weakref
from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components, dijkstra
from threadpoolctl import threadpool_limits

from elastic_bench.core.io import mesh_digest, write_atomically
from elastic_bench.core.mesh import Mesh
from elastic_bench.core.operators import SurfaceOperators, intrinsic_operators, mesh_operators
from elastic_bench.core.sparse_factor import factorize
from elastic_bench.core.validation import check_index_range, index_array

DEFAULT_BLOCK_BYTES = 64 * 2**20


class GeodesicError(ValueError):
    """Bad input to a geodesic computation (vertex ids out of range, mismatched pair arrays)."""


def _check_vertices(mesh: Mesh, vertices, label: str = "sources") -> np.ndarray:
    what = f"{mesh.name}: {label}"
    return check_index_range(index_array(vertices, what, GeodesicError), mesh.n_vertices, what, mesh.name, GeodesicError)


def _component_labels(mesh: Mesh) -> np.ndarray:
    return connected_components(mesh.adjacency, directed=False)[1]


def _mask_other_components(mesh: Mesh, sources: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """Set distances to vertices outside the source's connected component to ``inf``."""
    if mesh.n_components > 1:
        labels = _component_labels(mesh)
        rows[labels[None, :] != labels[sources][:, None]] = np.inf
    return rows


class _PerMesh:
    """Per-mesh prepared state of a backend (factorizations, solver objects), dropped with the mesh."""

    def __init__(self, prepare):
        self._prepare = prepare
        self._store: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()

    def __call__(self, mesh: Mesh):
        if mesh not in self._store:
            self._store[mesh] = self._prepare(mesh)
        return self._store[mesh]


def _one_source_at_a_time(mesh: Mesh, sources, distances_from) -> np.ndarray:
    """Rows ``distances_from(source)`` for solvers that take a single source vertex per call."""
    sources = _check_vertices(mesh, sources)
    rows = np.empty((sources.size, mesh.n_vertices))
    for r, s in enumerate(sources.tolist()):
        rows[r] = distances_from(s)
    return _mask_other_components(mesh, sources, rows)


@dataclass(frozen=True)
class ExactGeodesics:
    """Exact polyhedral geodesic distances (pygeodesic, one propagation per source; slow: use few sources)."""

    name = "exact"

    _solvers: _PerMesh = field(init=False, repr=False, compare=False, default_factory=lambda: _PerMesh(_exact_solver))

    def distances(self, mesh: Mesh, sources) -> np.ndarray:
        solver = self._solvers(mesh)
        rows = _one_source_at_a_time(mesh, sources, lambda s: solver.geodesicDistances(np.array([s], dtype=np.int32), None)[0])
        rows[rows >= 1e99] = np.inf  # the library's "unreached"
        return rows


def _exact_solver(mesh: Mesh):
    from pygeodesic.geodesic import PyGeodesicAlgorithmExact

    return PyGeodesicAlgorithmExact(mesh.vertices, mesh.faces.astype(np.int32))


@dataclass(frozen=True)
class FastMarchingGeodesics:
    """Fast marching distances (potpourri3d's geometry-central solver, one march per source)."""

    name = "fast_marching"

    _solvers: _PerMesh = field(init=False, repr=False, compare=False, default_factory=lambda: _PerMesh(_fmm_solver))

    def distances(self, mesh: Mesh, sources) -> np.ndarray:
        solver = self._solvers(mesh)
        return _one_source_at_a_time(mesh, sources, lambda s: np.asarray(solver.compute_distance([[(s, [])]])).ravel())


def _fmm_solver(mesh: Mesh):
    import potpourri3d as pp3d

    return pp3d.MeshFastMarchingDistanceSolver(mesh.vertices, mesh.faces)


@dataclass(frozen=True)
class DijkstraGeodesics:
    """Shortest paths along mesh edges weighted by length (scipy csgraph); overestimates geodesics."""

    name = "dijkstra"

    def distances(self, mesh: Mesh, sources) -> np.ndarray:
        sources = _check_vertices(mesh, sources)
        if sources.size == 0:
            return np.empty((0, mesh.n_vertices))
        return np.atleast_2d(dijkstra(mesh.adjacency, directed=False, indices=sources))


TRIANGULATIONS = {"intrinsic_delaunay": intrinsic_operators, "mesh": mesh_operators}


@dataclass(frozen=True)
class HeatGeodesics:
    """Heat method (Crane, Weischedel, Wardetzky 2013), on the intrinsic Delaunay triangulation by default.

    Per mesh: the operators of ``triangulation`` (:mod:`elastic_bench.core.operators`) and factorizations of
    ``M + t W`` (t = ``t_coef`` * mean edge length^2) and ``W + eps M``. Per block of sources (multi-RHS):
    heat ``u = (M + t W)^-1 delta``; unit field ``X = -grad u / |grad u|`` per face; Poisson
    ``W phi = G^T A X``; distance ``phi - phi(source)``. Boundaries get Neumann conditions.

    ``triangulation="intrinsic_delaunay"`` (default) keeps every cotan weight non-negative, so the heat
    step has a maximum principle on any mesh (Sharp, Soliman, Crane 2019); ``"mesh"`` uses the mesh's
    own triangles, as the heat method was first stated: on meshes with thin obtuse triangles it returns
    distances a third of the truth and negative values (TOSCA and cat/lion meshes; kept to show it).
    ``t_coef`` = 1 (t = h^2, as Crane et al. recommend) keeps the deviation from exact geodesics within
    3% on every sampled mesh of every shared dataset (tests/test_judge.py); 0.5 is closer on uniform
    meshes (FAUST 1.0% against 1.9%) but 4.6% off on the non-uniform lion (smaller t is noisier where
    the mesh is coarse, larger t smooths and overestimates). ``block_bytes`` bounds the working memory
    of one block.
    """

    t_coef: float = 1.0
    triangulation: str = "intrinsic_delaunay"
    block_bytes: int = DEFAULT_BLOCK_BYTES

    _solvers: _PerMesh = field(init=False, repr=False, compare=False, default=None)

    def __post_init__(self):
        if not self.t_coef > 0:
            raise GeodesicError(f"t_coef must be positive, got {self.t_coef}")
        if self.triangulation not in TRIANGULATIONS:
            raise GeodesicError(f"unknown triangulation {self.triangulation!r}; use one of {sorted(TRIANGULATIONS)}")
        operators = TRIANGULATIONS[self.triangulation]
        object.__setattr__(self, "_solvers", _PerMesh(lambda mesh: _HeatSolver(operators(mesh), self.t_coef)))

    @property
    def name(self) -> str:
        prefix = "heat" if self.triangulation == "mesh" else "heat_idt"
        return f"{prefix}(t_coef={self.t_coef:g})"

    def distances(self, mesh: Mesh, sources) -> np.ndarray:
        sources = _check_vertices(mesh, sources)
        solver = self._solvers(mesh)
        # Working set per source: heat, gradient and field (3 f each), divergence and potential.
        per_source = 8 * (3 * mesh.n_vertices + 6 * mesh.n_faces)
        block = max(1, self.block_bytes // per_source)
        rows = np.empty((sources.size, mesh.n_vertices))
        # SuperLU's multi-RHS solves call BLAS on small supernodes: threaded BLAS makes them ~15x slower.
        with threadpool_limits(1, user_api="blas"):
            for start in range(0, sources.size, block):
                chunk = sources[start : start + block]
                rows[start : start + chunk.size] = solver.distances(chunk)
        return _mask_other_components(mesh, sources, rows)


class _HeatSolver:
    """The two factorizations of the heat method over one triangulation's operators."""

    def __init__(self, ops: SurfaceOperators, t_coef: float):
        self.ops = ops
        mass = sp.diags(ops.mass)
        t = t_coef * ops.mean_edge**2
        self.heat = factorize(mass + t * ops.stiffness, superlu={"permc_spec": "COLAMD"})
        # W is singular (constants); a tiny mass shift makes it invertible and leaves phi - phi(source) intact.
        self.poisson = factorize(ops.stiffness + 1e-8 * mass, superlu={"permc_spec": "COLAMD"})

    def distances(self, sources: np.ndarray) -> np.ndarray:
        ops, k = self.ops, sources.size
        delta = np.zeros((ops.stiffness.shape[0], k), order="F")
        delta[sources, np.arange(k)] = 1.0
        u = np.ascontiguousarray(self.heat.solve(delta))
        grad = (ops.gradient @ u).reshape(ops.n_faces, ops.dim, k)
        norm = np.sqrt(np.einsum("fds,fds->fs", grad, grad))
        grad /= -np.where(norm > 0, norm, 1.0)[:, None, :]
        phi = self.poisson.solve(np.asfortranarray(ops.divergence @ grad.reshape(ops.dim * ops.n_faces, k)))
        return (phi - phi[sources, np.arange(k)]).T


# ---------------------------------------------------------------------------------------- pairs
def pair_distances(
    backend, mesh: Mesh, a, b, cache: "GeodesicCache | None" = None, block_bytes: int = DEFAULT_BLOCK_BYTES
) -> np.ndarray:
    """(len(a),) geodesic distances between ``a[k]`` and ``b[k]`` on ``mesh``, measured from ``b[k]``.

    Rows are always taken at the ``b`` side (in the evaluation the ground-truth side, the same for every
    map on a shape) and pass through a :class:`GeodesicCache` (a private one when none is given), so a
    map's distances never depend on the other maps evaluated with it, nor on the cache's state: the
    heat method is not symmetric, d(a, b) != d(b, a). ``block_bytes`` worth of rows at a time; pairs
    with ``a[k] == b[k]`` are 0 without any computation.
    """
    a = _check_vertices(mesh, a, "a")
    b = _check_vertices(mesh, b, "b")
    if a.shape != b.shape:
        raise GeodesicError(f"{mesh.name}: pair arrays differ in length ({a.size} and {b.size})")
    cache = cache if cache is not None else GeodesicCache()
    out = np.zeros(a.size)
    todo = np.flatnonzero(a != b)
    if todo.size == 0:
        return out
    a, b = a[todo], b[todo]
    sources = np.unique(b)
    row_index = np.searchsorted(sources, b)
    order = np.argsort(row_index, kind="stable")
    rows_per_block = max(1, block_bytes // (8 * mesh.n_vertices))
    for start in range(0, sources.size, rows_per_block):
        block = sources[start : start + rows_per_block]
        rows = cache.rows(backend, mesh, block)
        lo, hi = np.searchsorted(row_index[order], [start, start + block.size])
        sel = order[lo:hi]
        out[todo[sel]] = rows[row_index[sel] - start, a[sel]]
    cache.flush()
    return out


# ---------------------------------------------------------------------------------------- cache
class GeodesicCache:
    """Rows of geodesic distances per (shape, backend), kept as float32.

    In memory up to ``max_bytes`` (least recently used shapes are dropped first); with ``root`` also
    on disk as ``<root>/<mesh digest>-<backend>.npz``, written atomically by :meth:`flush`.
    """

    def __init__(self, root: str | Path | None = None, max_bytes: int = 1 << 30):
        self.root = Path(root) if root is not None else None
        self.max_bytes = max_bytes
        self._entries: OrderedDict[str, dict[int, np.ndarray]] = OrderedDict()
        self._dirty: set[str] = set()

    @staticmethod
    def key(backend, mesh: Mesh) -> str:
        return f"{mesh_digest(mesh)[:24]}-{re.sub(r'[^A-Za-z0-9_.=-]+', '_', backend.name)}"

    def _entry(self, key: str) -> dict[int, np.ndarray]:
        if key not in self._entries:
            entry: dict[int, np.ndarray] = {}
            path = self.root / f"{key}.npz" if self.root is not None else None
            if path is not None and path.exists():
                with np.load(path) as data:
                    entry = dict(zip(data["vertices"].tolist(), data["rows"]))
            self._entries[key] = entry
        self._entries.move_to_end(key)
        return self._entries[key]

    def rows(self, backend, mesh: Mesh, sources) -> np.ndarray:
        """(len(sources), n) distance rows, computing (and remembering) the missing ones."""
        sources = _check_vertices(mesh, sources)
        key = self.key(backend, mesh)
        entry = self._entry(key)
        missing = np.array(sorted({int(s) for s in sources} - entry.keys()), dtype=np.int64)
        if missing.size:
            for s, row in zip(missing.tolist(), backend.distances(mesh, missing).astype(np.float32)):
                entry[s] = row
            self._dirty.add(key)
        out = np.stack([entry[int(s)] for s in sources]) if sources.size else np.empty((0, mesh.n_vertices))
        self._evict()
        return out.astype(np.float64)

    def flush(self) -> None:
        """Write the shapes with new rows to disk (no-op without ``root``)."""
        if self.root is not None:
            for key in list(self._dirty):
                if key in self._entries:
                    entry = self._entries[key]
                    vertices = np.fromiter(entry.keys(), dtype=np.int64, count=len(entry))
                    rows = np.stack(list(entry.values()))
                    write_atomically(self.root / f"{key}.npz", lambda fh: np.savez(fh, vertices=vertices, rows=rows))
        self._dirty.clear()

    def _evict(self) -> None:
        def size(entry):
            return sum(r.nbytes for r in entry.values())

        while len(self._entries) > 1 and sum(size(e) for e in self._entries.values()) > self.max_bytes:
            key, _ = next(iter(self._entries.items()))
            if key in self._dirty:
                self.flush()
            del self._entries[key]
