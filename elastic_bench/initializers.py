"""Initializers: the first stage of a method, from a pair's inputs to a first correspondence.

Each is a small frozen dataclass configured by constructor arguments (a Hydra ``_target_``) with
``__call__(pair: PairInputs, basis1: Basis, basis2: Basis) -> Correspondence``. Inputs are validated
(landmarks, file maps, ground truth, k against the bases) before any work is spent.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

from elastic_bench import fmap as fm
from elastic_bench.bases.cache import BasisCache
from elastic_bench.bases.laplace import LaplaceBeltramiBasis
from elastic_bench.basis import Basis, BasisError
from elastic_bench.correspondence import Correspondence, PairInputs
from elastic_bench.convert import make_converter
from elastic_bench.knn import single_threaded_blas
from elastic_bench.oriented_fmap import MODES, minimize, oriented_energy
from elastic_bench.validation import check_k, landmark_pairs, vertex_map


class InitializerError(ValueError):
    """Inputs an initializer cannot use (missing or malformed landmarks, map file, ground truth)."""


def _positive_k(k: int, who: str) -> None:
    if k < 1:
        raise InitializerError(f"{who}: k must be positive, got {k}")


def pair_landmarks(pair: PairInputs, who: str) -> np.ndarray:
    """The pair's landmarks as a validated (L, 2) int array of (source vertex, target vertex)."""
    if pair.landmarks is None:
        raise InitializerError(f"{who}: pair {pair.name!r} has no landmarks")
    return landmark_pairs(pair.landmarks, pair.source.n_vertices, pair.target.n_vertices,
                          f"{who}: pair {pair.name!r}", InitializerError)


def _ground_truth_map(pair: PairInputs, who: str) -> np.ndarray:
    if pair.ground_truth is None:
        raise InitializerError(f"{who}: pair {pair.name!r} has no ground truth (this initializer is for ablations)")
    return pair.ground_truth.validate(pair.source, pair.target).vertex_map(pair.source)


def _from_fmap(fmap: np.ndarray, basis1: Basis, basis2: Basis, regularized: bool, step: str, t0: float) -> Correspondence:
    conv = make_converter(basis1, basis2, fmap.shape[0], regularized, fast=False)
    p2p = conv.vertex_map(fmap)
    history = [{"step": step, "k": fmap.shape[0], "seconds": time.perf_counter() - t0, "final": True}]
    return Correspondence(p2p, fmap, basis1.tag, history)


@dataclass(frozen=True)
class LandmarkInit:
    """k x k functional map aligning the basis functions at the pair's landmarks (Eq. 15), and its
    vertex map (Eq. 13 if ``regularized`` else Eq. 16).

    ``align``: ``"values"`` aligns the basis functions' values at the landmarks (Eq. 15 as printed);
    ``"deltas"`` aligns the landmarks' delta functions as the bases represent them, which is what the
    regularized vertex map (Eq. 13) compares: the map then sends each landmark to its partner whenever
    the k x k system can hold exactly, in a non-orthogonal basis too (see :func:`fmap.landmark_fmap`).
    Both are the same for orthonormal bases (LB)."""

    k: int = 5
    regularized: bool = True
    align: str = "values"
    needs = ("landmarks",)  # pair annotations checked before any work (see elastic_bench.runner)

    def __post_init__(self):
        _positive_k(self.k, "LandmarkInit")
        if self.align not in fm.LANDMARK_ALIGNMENTS:
            raise InitializerError(f"LandmarkInit: align must be one of {fm.LANDMARK_ALIGNMENTS}, got {self.align!r}")
        if self.align == "deltas" and not self.regularized:
            raise InitializerError("LandmarkInit: align='deltas' matches the regularized vertex map (Eq. 13); "
                                   "use regularized=true, or align='values' with Eq. 16")

    @property
    def basis_k(self) -> int:
        """Functions of its bases the stage uses (checked against the bases before any work)."""
        return self.k

    def __call__(self, pair: PairInputs, basis1: Basis, basis2: Basis) -> Correspondence:
        t0 = time.perf_counter()
        landmarks = pair_landmarks(pair, "LandmarkInit")
        check_k(self.k, basis1, basis2, "LandmarkInit", BasisError)
        fmap = fm.landmark_fmap(landmarks, basis1, basis2, self.k, self.align)
        return _from_fmap(fmap, basis1, basis2, self.regularized, "landmarks", t0)


@dataclass(frozen=True)
class IdentityInit:
    """The identity functional map of size k and its vertex map."""

    k: int = 5
    regularized: bool = True
    needs = ()

    def __post_init__(self):
        _positive_k(self.k, "IdentityInit")

    @property
    def basis_k(self) -> int:
        return self.k

    def __call__(self, pair: PairInputs, basis1: Basis, basis2: Basis) -> Correspondence:
        t0 = time.perf_counter()
        check_k(self.k, basis1, basis2, "IdentityInit", BasisError)
        return _from_fmap(np.eye(self.k), basis1, basis2, self.regularized, "identity", t0)


@dataclass(frozen=True)
class FileMapInit:
    """A source -> target vertex map read from a text file (one target index per source vertex; floats
    such as ``1.0e+02`` are accepted when integral), or the pair's own ``initial_map`` when ``path`` is None.
    ``index_base`` is subtracted (1 for 1-based files)."""

    path: str | None = None
    index_base: int = 0

    def __post_init__(self):
        if self.path is not None and not Path(self.path).is_file():
            raise FileNotFoundError(f"FileMapInit: map file not found: {self.path}")

    @property
    def needs(self) -> tuple[str, ...]:
        return ("initial_map",) if self.path is None else ()

    def __call__(self, pair: PairInputs, basis1: Basis | None = None, basis2: Basis | None = None) -> Correspondence:
        t0 = time.perf_counter()
        if self.path is None:
            if pair.initial_map is None:
                raise InitializerError(f"FileMapInit: no path given and pair {pair.name!r} has no initial map")
            raw, name = np.asarray(pair.initial_map), f"initial map of pair {pair.name!r}"
        else:
            path = Path(self.path)
            try:
                raw = np.loadtxt(path, ndmin=1)
            except ValueError as exc:
                raise InitializerError(f"FileMapInit: {path} is not a column of vertex indices ({exc})") from exc
            if raw.ndim == 2 and raw.shape[1] == 1:
                raw = raw[:, 0]
            name = str(path)
        p2p = vertex_map(raw - self.index_base, pair.target.n_vertices, pair.source.n_vertices, name, integral_floats=True)
        return Correspondence(p2p, history=[{"step": "file_map", "seconds": time.perf_counter() - t0, "final": True}])


@dataclass(frozen=True)
class GroundTruthProjection:
    """The ground-truth vertex map represented at k (Eq. 4) and converted back (Eq. 13 or 16);
    for ablations (paper Fig. 9 and 10)."""

    k: int = 10
    regularized: bool = True
    needs = ()

    def __post_init__(self):
        _positive_k(self.k, "GroundTruthProjection")

    @property
    def basis_k(self) -> int:
        return self.k

    def __call__(self, pair: PairInputs, basis1: Basis, basis2: Basis) -> Correspondence:
        check_k(self.k, basis1, basis2, "GroundTruthProjection", BasisError)
        t0 = time.perf_counter()
        gt = _ground_truth_map(pair, "GroundTruthProjection")
        with single_threaded_blas():
            conv = make_converter(basis1, basis2, self.k, self.regularized)
            fmap = conv.fmap(gt, self.k)
            p2p = conv.vertex_map(fmap)
        history = [{"step": "ground_truth_projection", "k": self.k, "seconds": time.perf_counter() - t0, "final": True}]
        return Correspondence(p2p, conv.to_basis(fmap), basis1.tag, history)


@dataclass(frozen=True)
class NoisyGroundTruth:
    """The ground-truth map with every image replaced by a uniformly drawn target vertex within
    Euclidean distance ``sigma`` of it (in units of sqrt(target area); the true image included), seeded."""

    sigma: float = 0.02
    seed: int = 0
    needs = ()

    def __post_init__(self):
        if not self.sigma >= 0:
            raise InitializerError(f"NoisyGroundTruth: sigma must be non-negative, got {self.sigma}")

    def __call__(self, pair: PairInputs, basis1: Basis | None = None, basis2: Basis | None = None) -> Correspondence:
        t0 = time.perf_counter()
        gt = _ground_truth_map(pair, "NoisyGroundTruth")
        vertices = pair.target.vertices / np.sqrt(pair.target.total_area)
        m = len(vertices)
        close = cKDTree(vertices).query_pairs(self.sigma, output_type="ndarray")
        rows = np.concatenate([close[:, 0], close[:, 1], np.arange(m)])
        cols = np.concatenate([close[:, 1], close[:, 0], np.arange(m)])
        ball = sp.csr_matrix((np.ones(rows.size, bool), (rows, cols)), shape=(m, m))
        counts = np.diff(ball.indptr)[gt]
        offsets = (np.random.default_rng(self.seed).random(gt.size) * counts).astype(np.int64)
        p2p = ball.indices[ball.indptr[gt] + offsets].astype(np.int64)
        return Correspondence(p2p, history=[{"step": "noisy_ground_truth", "seconds": time.perf_counter() - t0, "final": True}])


@dataclass(frozen=True)
class DescriptorInit:
    """The paper's Sec. 5.2 LB functional map: WKS descriptors (optionally also at the landmarks),
    Laplacian commutativity, descriptor commutativity and optionally the orientation-preserving term,
    solved by pyFM's ``FunctionalMapping`` on *our* LB eigenpairs (same meshes, vertex order and mass),
    then converted to a vertex map (Eq. 14).

    The LB bases given to the stage are used when they are scalar LB bases with the constant function
    and at least ``max(k, k_descriptors)`` functions, and the functional map is returned in them; otherwise
    an LB basis is computed (in ``cache``, the run's, which the runner passes to every stage that has the
    field) and only the vertex map is returned.
    """

    k: int = 20
    n_descriptors: int = 100
    k_descriptors: int = 128
    landmarks: bool = True
    subsample_step: int = 5
    w_descr: float = 1.0
    w_lap: float = 1e-2
    w_dcomm: float = 1e-1
    w_orient: float = 0.0
    orient_reversing: bool = False
    cache: BasisCache | None = field(default=None, repr=False, compare=False)  # the run's (not a config key)

    def __post_init__(self):
        _positive_k(self.k, "DescriptorInit")

    @property
    def basis_k(self) -> int:
        return self.k

    @property
    def needs(self) -> tuple[str, ...]:
        return ("landmarks",) if self.landmarks else ()

    def __call__(self, pair: PairInputs, basis1: Basis, basis2: Basis) -> Correspondence:
        from pyFM.functional import FunctionalMapping

        t0 = time.perf_counter()
        landmarks = pair_landmarks(pair, "DescriptorInit") if self.landmarks else None
        need = max(self.k, self.k_descriptors)
        (lb1, own1), (lb2, own2) = (_lb_basis(b, mesh, need, self.cache) for b, mesh in ((basis1, pair.source), (basis2, pair.target)))
        # pyFM's mesh1 is our target and its mesh2 our source: then its FM_12 (k2 x k1) is our C12.
        model = FunctionalMapping(_pyfm_mesh(pair.target, lb2), _pyfm_mesh(pair.source, lb1))
        model.preprocess(
            n_descr=self.n_descriptors,
            descr_type="WKS",
            landmarks=None if landmarks is None else landmarks[:, ::-1],
            subsample_step=self.subsample_step,
            k_process=max(self.k, self.k_descriptors),
            k_descr=self.k_descriptors,
        )
        model.fit(
            K=(self.k, self.k),
            w_descr=self.w_descr,
            w_lap=self.w_lap,
            w_dcomm=self.w_dcomm,
            w_orient=self.w_orient,
            orient_reversing=self.orient_reversing,
        )
        fmap = np.asarray(model.FM_12)
        p2p = fm.orthonormal_vertex_map(fmap, lb1, lb2)
        history = [{"step": "descriptors", "k": self.k, "seconds": time.perf_counter() - t0, "final": True}]
        if own1 and own2:
            return Correspondence(p2p, fmap, basis1.tag, history)
        return Correspondence(p2p, history=history)


@dataclass(frozen=True)
class OrientedDescriptorInit:
    """The BCICP collections' own initial maps (Ren et al. 2018): a k x k LB functional map from projected
    WKS descriptors, descriptor and Laplacian commutativity and the orientation-preserving (``mode:
    direct``) or -reversing (``symmetric``) term, written in :mod:`elastic_bench.oriented_fmap`, then
    converted to a vertex map (Eq. 14). Defaults are the release's TOSCA values; it used
    ``energy_step: 10`` on FAUST. LB bases as in :class:`DescriptorInit`."""

    k: int = 50
    mode: str = "direct"
    n_energies: int = 100
    energy_step: int = 20
    a: float = 0.1
    b: float = 1.0
    c: float = 0.1
    beta: float = 0.1
    cache: BasisCache | None = field(default=None, repr=False, compare=False)  # the run's (not a config key)
    needs = ()

    def __post_init__(self):
        _positive_k(self.k, "OrientedDescriptorInit")
        if self.mode not in MODES:
            raise InitializerError(f"OrientedDescriptorInit: mode must be one of {MODES}, got {self.mode!r}")
        if not (self.n_energies >= 1 and 1 <= self.energy_step <= self.n_energies):
            raise InitializerError(f"OrientedDescriptorInit: need n_energies >= energy_step >= 1, got "
                                   f"{self.n_energies} and {self.energy_step}")

    @property
    def basis_k(self) -> int:
        return self.k

    def energy(self, pair: PairInputs, lb1: Basis, lb2: Basis):
        """The release's energy over our C12 (k x k in the first k functions of the LB bases ``lb1``, ``lb2``)
        and its fixed first column: C12 pulls target functions back to the source, the release's map from
        the target to the source."""
        spectral = [(lb.functions[:, 0, :self.k], lb.eigenvalues[:self.k], lb.mass) for lb in (lb1, lb2)]
        return oriented_energy(pair.target, spectral[1], pair.source, spectral[0], self.mode, self.n_energies,
                               self.energy_step, self.a, self.b, self.c, self.beta)

    def __call__(self, pair: PairInputs, basis1: Basis, basis2: Basis) -> Correspondence:
        t0 = time.perf_counter()
        (lb1, own1), (lb2, own2) = (_lb_basis(b, mesh, self.k, self.cache) for b, mesh in ((basis1, pair.source), (basis2, pair.target)))
        fmap = minimize(*self.energy(pair, lb1, lb2))
        p2p = fm.orthonormal_vertex_map(fmap, lb1, lb2)
        history = [{"step": f"oriented_descriptors({self.mode})", "k": self.k, "seconds": time.perf_counter() - t0, "final": True}]
        if own1 and own2:
            return Correspondence(p2p, fmap, basis1.tag, history)
        return Correspondence(p2p, history=history)


def _lb_basis(basis: Basis, mesh, need: int, cache: BasisCache | None) -> tuple[Basis, bool]:
    """The stage's own basis and True when it is a scalar LB basis with the constant function and at least
    ``need`` functions; else an LB basis of ``need`` functions from ``cache`` (or a private one) and False."""
    own = basis.kind == "lb" and basis.n_channels == 1 and basis.k >= need and not basis.params.get("drop_constant", False)
    if own:
        return basis, True
    return (cache or BasisCache()).get(LaplaceBeltramiBasis(k=need), mesh), False


def _pyfm_mesh(mesh, lb: Basis):
    """A pyFM TriMesh of our mesh (same vertex order) carrying our LB eigenpairs and lumped mass."""
    from pyFM.mesh import TriMesh

    tri = TriMesh(np.array(mesh.vertices), np.array(mesh.faces), name=mesh.name)
    tri.eigenvalues = np.array(lb.eigenvalues)
    tri.eigenvectors = np.array(lb.functions[:, 0, :])
    tri.mass = sp.diags(lb.mass).tocsc()
    return tri
