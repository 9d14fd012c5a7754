"""Elastic eigenmodes (paper Sec. 2): vector-valued, and projected on vertex normals.

``H psi = lambda Mbar psi`` with H the shell Hessian at the identity (:func:`shell_hessian`) and
``Mbar = diag(M, M, M)``; the 6 rigid motions span the kernel of H on a connected mesh and are dropped.
The projected functions ``phi_i(v) = n_v . psi_i(v)`` are not orthogonal: their reduced mass is full and can
be ill-conditioned for large k (see :func:`check_gram_rank`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy.sparse.linalg import ArpackNoConvergence

from elastic_bench.bases.eigen import smallest_eigenpairs
from elastic_bench.bases.shell import shell_hessian
from elastic_bench.core.basis import Basis, BasisError
from elastic_bench.core.mesh import MASS_KINDS, Mesh

RIGID_MOTIONS = 6


def rigid_modes_first(values: np.ndarray, tol: float, gap: float = 1e-4) -> bool:
    """Whether the first ``RIGID_MOTIONS`` eigenvalues (ascending) are the rigid motions and the next one is
    not: all at most ``tol`` in magnitude, or, where round-off spreads them a little beyond ``tol`` (seen at
    1.3e-6 on a 10k-vertex SHREC'20 camel), all below ``gap`` times a next eigenvalue that is itself above
    ``tol`` (there the gap is five orders of magnitude; a disconnected or flat mesh has no such gap)."""
    zero, first = float(np.abs(values[:RIGID_MOTIONS]).max()), float(values[RIGID_MOTIONS])
    return first > tol and zero <= max(tol, gap * first)


@dataclass(frozen=True)
class ElasticBasis:
    """Builder of the first k non-rigid elastic eigenmodes of a mesh.

    ``vector=False`` gives the projected scalar basis (n, 1, k), kind ``"elastic"``; ``vector=True`` the
    Mbar-orthonormal vector modes (n, 3, k), kind ``"elastic_vector"``. ``bending_weight`` is the paper's
    delta^2 (1e-4 by default; Sec. 5.1 uses 1e-5). ``shift`` (negative, for shift-invert) and
    ``zero_mode_tol`` (|lambda| at or below it counts as a rigid motion) are in the units of a unit-area
    shape and divided by the mesh's total area, as eigenvalues scale. On unit-area meshes the rigid modes
    come out near 1e-11 and the first elastic mode well above 1e-3 (about 0.2 on FAUST), so the defaults sit
    far from both.
    """

    k: int = 200
    bending_weight: float = 1e-4
    vector: bool = False
    mu: float = 1.0
    lam: float = 1.0
    mass: str = "voronoi"
    shift: float = -1e-3
    zero_mode_tol: float = 1e-6

    @property
    def kind(self) -> str:
        return "elastic_vector" if self.vector else "elastic"

    def params(self) -> dict:
        return {"kind": self.kind, **asdict(self)}

    def __post_init__(self):
        """Parameters that need no mesh are checked when the builder is made, before any work."""
        if self.k < 1:
            raise BasisError(f"k must be positive, got {self.k}")
        if self.shift >= 0:
            raise BasisError(f"shift must be negative (the Hessian is singular), got {self.shift}")
        if self.bending_weight < 0 or self.mu <= 0 or self.mu / 2 + self.lam / 4 <= 0:
            raise BasisError(
                f"need bending_weight >= 0, mu > 0 and mu/2 + lam/4 > 0, got {self.bending_weight}, {self.mu}, {self.lam}"
            )
        if self.mass not in MASS_KINDS:
            raise BasisError(f"mass must be one of {MASS_KINDS}, got {self.mass!r}")

    def max_k(self, n_vertices: int) -> int:
        """The most modes a mesh of ``n_vertices`` allows: the 3n dofs less the rigid motions (vector modes);
        projected modes are n scalar functions, so at most n - 1 of them can be independent beyond rigidity."""
        return 3 * n_vertices - RIGID_MOTIONS - 1 if self.vector else n_vertices - 1

    def _check(self, mesh: Mesh) -> None:
        if self.k > self.max_k(mesh.n_vertices):
            raise BasisError(f"{mesh.name}: k = {self.k} {self.kind} modes exceed the {self.max_k(mesh.n_vertices)} "
                             f"that a mesh of {mesh.n_vertices} vertices ({3 * mesh.n_vertices} dofs) allows")
        if mesh.n_components > 1:
            raise BasisError(
                f"{mesh.name}: the mesh has {mesh.n_components} connected components, so its elastic energy has "
                f"{RIGID_MOTIONS * mesh.n_components} rigid motions instead of {RIGID_MOTIONS}; "
                "compute the basis per component"
            )

    def compute(self, mesh: Mesh, solver: str = "arpack") -> Basis:
        """The basis of ``mesh``; ``solver`` is :func:`elastic_bench.bases.eigen.smallest_eigenpairs`' (not a parameter
        of the builder: every cached and committed basis is ARPACK's; ``bench bases --solvers`` compares them)."""
        self._check(mesh)
        mass = mesh.mass(self.mass)
        hessian = shell_hessian(mesh.vertices, mesh.faces, self.bending_weight, self.mu, self.lam)
        area = mesh.total_area
        tol = self.zero_mode_tol / area
        try:
            values, vectors = smallest_eigenpairs(hessian, np.tile(mass, 3), self.k + RIGID_MOTIONS, self.shift / area,
                                                  solver=solver)
        except ArpackNoConvergence as exc:  # a large near-zero cluster (a degenerate kernel) can stall ARPACK
            converged = np.sort(np.asarray(exc.eigenvalues).real)
            if converged.size > RIGID_MOTIONS and np.count_nonzero(np.abs(converged) <= tol) > RIGID_MOTIONS:
                values = converged  # enough to tell: reported below as the degenerate kernel it is
            else:
                raise BasisError(f"{mesh.name}: the elastic eigensolver did not converge ({exc})") from exc
        if not rigid_modes_first(values, tol):
            n_zero = int(np.count_nonzero(np.abs(values) <= tol))
            raise BasisError(
                f"{mesh.name}: found {n_zero} near-zero elastic modes (|lambda| <= {tol:.3g}) where a connected mesh "
                f"has exactly {RIGID_MOTIONS} rigid motions; the mesh is disconnected or degenerate (e.g. flat with "
                f"bending_weight = 0), or zero_mode_tol = {self.zero_mode_tol:g} does not fit its spectrum "
                f"(smallest eigenvalues: {np.array2string(values[:RIGID_MOTIONS + 2], precision=3)})"
            )
        values, vectors = values[RIGID_MOTIONS:], vectors[:, RIGID_MOTIONS:]
        modes = vectors.reshape(3, mesh.n_vertices, self.k).transpose(1, 0, 2)  # (n, 3, k)
        if not self.vector:
            modes = np.einsum("vc,vck->vk", mesh.vertex_normals, modes)[:, None, :]
        return Basis(np.ascontiguousarray(modes), mass, values, self.kind, self.params())


@dataclass(frozen=True)
class GramCondition:
    """Conditioning of a reduced mass ``M_k = Phi_k^T M Phi_k``: its 2-norm condition number and numerical rank."""

    k: int
    condition: float
    rank: int

    @property
    def full_rank(self) -> bool:
        return self.rank == self.k


def gram_condition(basis: Basis, k: int | None = None, rtol: float = 1e-10) -> GramCondition:
    """Condition number and numerical rank (eigenvalues above ``rtol`` x the largest) of ``basis.gram(k)``."""
    eig = np.linalg.eigvalsh(basis.gram(k))
    largest = eig[-1]
    condition = float(largest / eig[0]) if eig[0] > 0 else float("inf")
    return GramCondition(len(eig), condition, int(np.count_nonzero(eig > rtol * largest)))


def check_gram_rank(basis: Basis, k: int | None = None, rtol: float = 1e-10) -> GramCondition:
    """:func:`gram_condition`, raising :class:`BasisError` when the first k functions are numerically dependent
    (their pseudo-inverse ``M_k^{-1} Phi_k^T M``, paper Eq. 4, would be meaningless)."""
    report = gram_condition(basis, k, rtol)
    if not report.full_rank:
        raise BasisError(
            f"the first {report.k} functions of the {basis.kind} basis are numerically dependent: their reduced mass "
            f"has rank {report.rank} (condition {report.condition:.3g}, rtol {rtol:g}); use a smaller k"
        )
    return report
