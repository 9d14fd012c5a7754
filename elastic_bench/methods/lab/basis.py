"""The landmark-adapted basis (LAB) of Panine, Kirgo and Ovsjanikov, CGF 2022 (Sec. 4).

On the shape M' with a geodesic disk cut around each landmark (:mod:`elastic_bench.methods.lab.disks`),
with cotan stiffness W of M' and boundary circles Gamma_1..Gamma_L:

- **Dirichlet-Steklov functions** of landmark i (Eq. 4): harmonic in M', zero on every Gamma_j (j != i),
  d_n u = sigma u on Gamma_i. Discretely ``S_i u = sigma B_i u`` with S_i the Dirichlet-to-Neumann
  operator of Gamma_i (the Schur complement W_gg - W_gI W_II^-1 W_Ig, other rings held at 0) and B_i the
  lumped ring length; the harmonic extension into the interior is -W_II^-1 W_Ig u.
- **Interior functions**: Dirichlet LB eigenfunctions, W_II phi = lambda M_II phi, zero on every ring.

Both families are W-orthogonal to each other (harmonic against zero-boundary functions), and every
function is scaled to unit Dirichlet energy (u^T W u = 1), the authors' normalization: the Dirichlet
energy is conformally invariant, which the matching (:mod:`elastic_bench.methods.lab.method`) relies on.
The order is the authors': ``k_steklov`` functions per landmark (landmark by landmark), then
``k_interior`` interior functions. Disk vertices carry 0 in every function (they are not in M').

The basis depends on the landmarks, so it is computed per pair by ``method=lab``
(:meth:`LandmarkAdaptedBasis.build_pair`). The runner's per-mesh call (:meth:`compute`, for
``basis@bases.lab: lab``) has no landmarks: it returns the basis' landmark-free limit, the first
``k_interior`` LB eigenfunctions (what the interior functions tend to as the disks shrink), which carries
the parameters to the stage.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass

import numpy as np
import scipy.linalg as sl
import scipy.sparse as sp

from elastic_bench.bases.eigen import apply_sign_rule, smallest_eigenpairs
from elastic_bench.methods.lab.disks import DiskCut, LandmarkError, check_landmarks, common_radii, cut_disks, ring_lengths
from elastic_bench.bases.laplace import LaplaceBeltramiBasis, cotan_laplacian
from elastic_bench.core.basis import Basis
from elastic_bench.evaluation.geodesics import HeatGeodesics
from elastic_bench.core.mesh import Mesh
from elastic_bench.core.sparse_factor import SUPERLU_SPD, factorize

KIND = "lab"


@dataclass(frozen=True)
class LandmarkBasis:
    """The landmark-adapted basis of one mesh and its landmarks.

    ``functions`` (n, k): W-normalized, Steklov blocks first (``steklov_slice(i)``), interior last.
    ``stiffness``: W of the cut mesh (n x n, zero on disk vertices); ``steklov_values`` (L, k_steklov) the
    sigmas; ``ring_mass[i]`` the lumped length of ring i; ``ring_modes[i]`` (|ring i|, k_steklov) the
    B-orthonormal Steklov vectors on ring i; ``landmark_flux[i]`` (|ring i|, L) the normal derivatives on
    ring i of the landmark harmonics h_j (1 on Gamma_j, 0 on the other rings), smoothed onto the Steklov
    modes of ring i (what the boundary initialization compares). ``seconds``: time per step of the build.
    """

    cut: DiskCut
    functions: np.ndarray
    eigenvalues: np.ndarray
    stiffness: sp.csr_matrix
    mass: np.ndarray
    steklov_values: np.ndarray
    ring_mass: tuple[np.ndarray, ...]
    ring_modes: tuple[np.ndarray, ...]
    landmark_flux: tuple[np.ndarray, ...]
    k_steklov: int
    k_interior: int
    params: dict
    seconds: dict

    @property
    def n_steklov(self) -> int:
        return self.k_steklov * len(self.cut.rings)

    def steklov_slice(self, i: int) -> slice:
        return slice(i * self.k_steklov, (i + 1) * self.k_steklov)

    def as_basis(self) -> Basis:
        """The framework's :class:`Basis` value (n, 1, k) with the mesh's lumped mass."""
        return Basis(self.functions[:, None, :], self.mass, self.eigenvalues, KIND, dict(self.params))


def _dirichlet_to_neumann(w: sp.csr_matrix, interior: np.ndarray, ring: np.ndarray, solve) -> tuple[np.ndarray, np.ndarray]:
    """(S, X): the DtN matrix of ``ring`` with every other ring at 0, and X = W_II^-1 W_Ig (harmonic extension -X u)."""
    w_ig = w[interior][:, ring].toarray()
    x = solve(w_ig)
    s = w[ring][:, ring].toarray() - w_ig.T @ x
    return 0.5 * (s + s.T), x


@dataclass(frozen=True)
class LandmarkAdaptedBasis:
    """Builder of the landmark-adapted basis: disks of geodesic ``radius`` (units of sqrt(area)),
    ``k_steklov`` Dirichlet-Steklov functions per landmark and ``k_interior`` Dirichlet LB functions
    (the authors' defaults: 10 and 120). For a pair (:meth:`build_pair`) a landmark's radius grows by
    factors 1.25 until its ring has ``min_ring`` vertices on both shapes (default k_steklov + 2: a FAUST
    5k leg has about 16 vertices around it). ``mass`` is the lumped mass kind of the interior eigenproblem."""

    radius: float = 0.04
    k_steklov: int = 10
    k_interior: int = 120
    min_ring: int = 12
    mass: str = "voronoi"
    shift: float = -1e-2

    kind = KIND

    def __post_init__(self):
        if not self.radius > 0:
            raise LandmarkError(f"LAB basis: radius must be positive, got {self.radius}")
        if self.min_ring < self.k_steklov + 2:
            raise LandmarkError(f"LAB basis: min_ring must be at least k_steklov + 2 = {self.k_steklov + 2}, got {self.min_ring}")
        if self.k_steklov < 1 or self.k_interior < 1:
            raise LandmarkError(f"LAB basis: k_steklov and k_interior must be positive, got {self.k_steklov}, {self.k_interior}")

    @property
    def k(self) -> int:
        """Functions per mesh without landmarks (:meth:`compute`); a pair adds k_steklov per landmark."""
        return self.k_interior

    def params(self) -> dict:
        return {"kind": self.kind, **asdict(self)}

    def max_k(self, n_vertices: int) -> int:
        return n_vertices - 1

    def compute(self, mesh: Mesh) -> Basis:
        """The landmark-free limit the runner caches per mesh: the first k_interior LB eigenfunctions
        (M-orthonormal), with this builder's parameters for the stage that builds the pair's basis."""
        lb = LaplaceBeltramiBasis(k=self.k_interior, mass=self.mass, shift=self.shift).compute(mesh)
        return Basis(lb.functions, lb.mass, lb.eigenvalues, KIND, self.params())

    def distances(self, mesh: Mesh, landmarks: np.ndarray) -> np.ndarray:
        """Geodesic distances (L, n) from the landmarks (heat method on the intrinsic Delaunay mesh)."""
        return HeatGeodesics().distances(mesh, landmarks)

    def build_pair(self, source: Mesh, target: Mesh, landmarks: np.ndarray) -> tuple[LandmarkBasis, LandmarkBasis]:
        """Both bases of a pair ((L, 2) landmark rows), each landmark's disks of one common radius."""
        ids = [check_landmarks(landmarks[:, side], mesh.n_vertices, mesh.name) for side, mesh in enumerate((source, target))]
        t0 = time.perf_counter()
        distances = [self.distances(mesh, lm) for mesh, lm in zip((source, target), ids)]
        seconds = (time.perf_counter() - t0) / 2
        t0 = time.perf_counter()
        radii = common_radii((source, target), ids, distances, self.radius, self.min_ring)
        choosing = (time.perf_counter() - t0) / 2
        bases = [self.build(mesh, lm, d, radii) for mesh, lm, d in zip((source, target), ids, distances)]
        for basis in bases:
            basis.seconds["geodesics"] = seconds
            basis.seconds["cut_and_steklov"] += choosing
        return bases[0], bases[1]

    def build(self, mesh: Mesh, landmarks, distances: np.ndarray | None = None, radii=None) -> LandmarkBasis:
        """The landmark-adapted basis of ``mesh`` for ``landmarks`` (vertex ids), disks of ``radii`` (default
        ``radius``); bad landmarks are a one-line :class:`LandmarkError` before any eigensolve."""
        ids = check_landmarks(landmarks, mesh.n_vertices, mesh.name)
        seconds, t0 = {}, time.perf_counter()
        if distances is None:
            distances = self.distances(mesh, ids)
        seconds["geodesics"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        cut = cut_disks(mesh, ids, self.radius if radii is None else radii, distances)
        short = [i for i, ring in enumerate(cut.rings) if len(ring) < self.k_steklov + 2]
        if short:
            i = short[0]
            raise LandmarkError(f"{mesh.name}: the ring around landmark {int(ids[i])} has {len(cut.rings[i])} vertices, "
                                f"too few for k_steklov = {self.k_steklov} Steklov functions; raise the radius ({cut.radius[i]:g})")
        if self.k_interior >= cut.interior.size:
            raise LandmarkError(f"{mesh.name}: k_interior = {self.k_interior} exceeds the {cut.interior.size} interior vertices")
        n = mesh.n_vertices
        w = cotan_laplacian(Mesh(mesh.vertices, mesh.faces[cut.kept_faces], mesh.name)).tocsr()
        mass = mesh.mass(self.mass)
        interior = cut.interior
        w_ii = w[interior][:, interior].tocsc()
        lu = factorize(w_ii, superlu=SUPERLU_SPD)
        functions = np.zeros((n, len(ids) * self.k_steklov + self.k_interior))
        sigmas, ring_mass, ring_modes, extensions = [], [], [], []
        for i, ring in enumerate(cut.rings):
            s, x = _dirichlet_to_neumann(w, interior, ring, lu.solve)
            b = ring_lengths(mesh, ring)
            values, vectors = sl.eigh(s, np.diag(b), subset_by_index=[0, self.k_steklov - 1])
            vectors = apply_sign_rule(vectors)
            block = slice(i * self.k_steklov, (i + 1) * self.k_steklov)
            scale = 1.0 / np.sqrt(np.maximum(values, 1e-300))
            functions[ring, block] = vectors * scale
            functions[interior, block] = -(x @ vectors) * scale
            sigmas.append(values)
            ring_mass.append(b)
            ring_modes.append(vectors)
            extensions.append(x)
        seconds["cut_and_steklov"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        lam, phi = smallest_eigenpairs(w_ii, mass[interior], self.k_interior, self.shift)
        functions[interior, len(ids) * self.k_steklov:] = phi / np.sqrt(lam)
        seconds["interior_eigensolve"] = time.perf_counter() - t0
        flux = []
        for i, ring in enumerate(cut.rings):
            w_gi = w[ring][:, interior]
            harmonics = np.stack([-extensions[j].sum(axis=1) for j in range(len(ids))], axis=1)  # h_j on the interior
            raw = w_gi @ harmonics  # discrete normal derivative of h_j on ring i (h_j = 0 there for j != i)
            modes = ring_modes[i]
            flux.append(modes @ (modes.T @ raw))
        eigenvalues = np.concatenate([*sigmas, lam])
        return LandmarkBasis(cut, functions, eigenvalues, w, mass, np.array(sigmas), tuple(ring_mass), tuple(ring_modes),
                             tuple(flux), self.k_steklov, self.k_interior, self.params(), seconds)
