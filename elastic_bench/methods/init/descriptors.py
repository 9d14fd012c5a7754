"""WKS descriptor starts (paper Sec. 5.2): the LB functional map from descriptor, Laplacian and
optionally orientation terms, solved by pyFM on our eigenpairs, and Ren et al. 2018's energy with
the orientation-preserving term solved by our own minimizer."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from elastic_bench.core import fmap as fm
from elastic_bench.bases.cache import BasisCache
from elastic_bench.bases.laplace import LaplaceBeltramiBasis
from elastic_bench.core.basis import Basis
from elastic_bench.core.correspondence import Correspondence, PairInputs
from elastic_bench.methods.init.orientation import MODES, minimize, oriented_energy
from elastic_bench.methods.init.common import InitializerError, check_positive_k, pair_landmarks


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
        check_positive_k(self.k, "DescriptorInit")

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
    direct``) or -reversing (``symmetric``) term, written in :mod:`elastic_bench.methods.init.orientation`, then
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
        check_positive_k(self.k, "OrientedDescriptorInit")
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
