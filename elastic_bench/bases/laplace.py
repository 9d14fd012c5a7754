"""Laplace-Beltrami eigenfunctions: cotan stiffness, lumped mass, shift-invert."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import scipy.sparse as sp

from elastic_bench.bases.eigen import smallest_eigenpairs
from elastic_bench.core.basis import Basis, BasisError
from elastic_bench.core.mesh import MASS_KINDS, Mesh


def cotan_laplacian(mesh: Mesh) -> sp.csr_matrix:
    """(n, n) positive semidefinite cotan stiffness W: W_ij = -(cot a_ij + cot b_ij) / 2, rows sum to 0."""
    f, cot = mesh.faces, mesh.cotangents
    # Corner c's cotangent weighs the opposite edge (c+1, c+2).
    i = np.concatenate([f[:, 1], f[:, 2], f[:, 0]])
    j = np.concatenate([f[:, 2], f[:, 0], f[:, 1]])
    w = 0.5 * np.concatenate([cot[:, 0], cot[:, 1], cot[:, 2]])
    n = mesh.n_vertices
    off = sp.coo_matrix((-w, (i, j)), shape=(n, n))
    off = off + off.T
    diag = -np.asarray(off.sum(axis=1)).ravel()
    return (off + sp.diags(diag)).tocsr()


@dataclass(frozen=True)
class LaplaceBeltramiBasis:
    """Builder of the first k LB eigenfunctions (M-orthonormal) of a mesh.

    ``drop_constant`` removes the constant eigenfunction (the paper's authors do; pyFM and ZoomOut keep
    it). ``mass`` is ``"voronoi"`` or ``"barycentric"``.
    """

    k: int = 200
    drop_constant: bool = False
    mass: str = "voronoi"
    shift: float = -1e-2

    kind = "lb"

    def params(self) -> dict:
        return {"kind": self.kind, **asdict(self)}

    def __post_init__(self):
        if self.k < 1:
            raise BasisError(f"k must be positive, got {self.k}")
        if self.mass not in MASS_KINDS:
            raise BasisError(f"mass must be one of {MASS_KINDS}, got {self.mass!r}")

    def max_k(self, n_vertices: int) -> int:
        """The most eigenfunctions a mesh of ``n_vertices`` allows (the eigensolver needs k < n)."""
        return n_vertices - 1 - int(self.drop_constant)

    def compute(self, mesh: Mesh) -> Basis:
        if self.k > self.max_k(mesh.n_vertices):
            raise BasisError(f"{mesh.name}: k = {self.k} LB eigenfunctions exceed the {self.max_k(mesh.n_vertices)} "
                             f"that a mesh of {mesh.n_vertices} vertices allows")
        mass = mesh.mass(self.mass)
        n_eig = self.k + int(self.drop_constant)
        values, vectors = smallest_eigenpairs(cotan_laplacian(mesh), mass, n_eig, self.shift)
        if self.drop_constant:
            values, vectors = values[1:], vectors[:, 1:]
        return Basis(vectors[:, None, :], mass, values, self.kind, self.params())
