"""The value every basis builder returns: functions, lumped mass, eigenvalues and provenance."""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field

import numpy as np


class BasisError(ValueError):
    """A basis that cannot be computed or used as asked (too few modes, wrong kernel, bad k)."""


@dataclass(frozen=True)
class Basis:
    """A truncatable set of k functions on the n vertices of a mesh.

    ``functions`` has shape (n, c, k): c = 1 for scalar bases (LB, projected elastic) and c = 3 for
    the vector-valued elastic basis. ``mass`` is the lumped (diagonal) vertex mass (n,), applied to
    every channel; ``eigenvalues`` (k,) are ascending. ``kind`` and ``params`` say what produced it.
    """

    functions: np.ndarray
    mass: np.ndarray
    eigenvalues: np.ndarray
    kind: str
    params: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.functions.ndim != 3 or self.functions.shape[1] not in (1, 3):
            raise BasisError(f"functions must have shape (n, 1 or 3, k), got {self.functions.shape}")
        n, _, k = self.functions.shape
        if self.mass.shape != (n,):
            raise BasisError(f"mass must have shape ({n},), got {self.mass.shape}")
        if self.eigenvalues.shape != (k,):
            raise BasisError(f"eigenvalues must have shape ({k},), got {self.eigenvalues.shape}")

    @property
    def n_vertices(self) -> int:
        return self.functions.shape[0]

    @property
    def n_channels(self) -> int:
        return self.functions.shape[1]

    @property
    def k(self) -> int:
        return self.functions.shape[2]

    @property
    def tag(self) -> str:
        """What a functional map in this basis is tied to (``Correspondence.fmap_basis``): its kind and its
        builder's parameters, so that two LB bases built differently (another k, the constant dropped) are
        different bases, while the LB part of a hybrid basis is the LB basis it was made of."""
        digest = hashlib.sha1(json.dumps(self.params, sort_keys=True, default=str).encode()).hexdigest()[:10]
        return f"{self.kind}:{digest}"

    def _check_k(self, k: int | None) -> int:
        if k is None:
            return self.k
        if not 1 <= k <= self.k:
            raise BasisError(f"asked for {k} functions of a {self.kind} basis that has {self.k}")
        return int(k)

    def truncate(self, k: int) -> "Basis":
        """The first k functions."""
        k = self._check_k(k)
        return Basis(self.functions[:, :, :k], self.mass, self.eigenvalues[:k], self.kind, dict(self.params))

    def stacked(self, k: int | None = None) -> np.ndarray:
        """(c*n, k) matrix with the channels stacked in dof order [x_0..x_{n-1}, y_0.., z_0..]."""
        k = self._check_k(k)
        return self.functions[:, :, :k].transpose(1, 0, 2).reshape(-1, k)

    def stacked_mass(self) -> np.ndarray:
        """(c*n,) diagonal of the block mass diag(M, .., M) matching :meth:`stacked`."""
        return np.tile(self.mass, self.n_channels)

    def rows(self, k: int | None = None) -> np.ndarray:
        """(n, c*k) per-vertex rows: vertex j's c x k block, flattened (the points of the vertex-map search)."""
        k = self._check_k(k)
        return self.functions[:, :, :k].reshape(self.n_vertices, -1)

    def gram(self, k: int | None = None) -> np.ndarray:
        """Reduced mass M_k = Phi_k^T M Phi_k (k, k), summed over channels."""
        phi = self.stacked(k)
        return phi.T @ (self.stacked_mass()[:, None] * phi)


HYBRID_KIND = "hybrid"  # the kind of a basis made by combine_bases (bases.NAME: hybrid)


def combine_bases(lb: Basis, elastic: Basis) -> Basis:
    """The hybrid basis of one mesh: LB functions first, then elastic ones; both must be scalar and share
    the lumped mass (the block-wise formulas apply one mass to both)."""
    if lb.n_vertices != elastic.n_vertices:
        raise BasisError(f"hybrid basis: the LB basis has {lb.n_vertices} vertices, the elastic {elastic.n_vertices}")
    if lb.n_channels != 1 or elastic.n_channels != 1:
        raise BasisError("hybrid basis: both parts must be scalar (use the projected elastic basis, vector: false)")
    if not np.allclose(lb.mass, elastic.mass, rtol=1e-12, atol=0):
        raise BasisError("hybrid basis: the LB and elastic bases use different lumped masses (set the same `mass:`)")
    functions = np.concatenate([lb.functions, elastic.functions], axis=2)
    params = {"kind": HYBRID_KIND, "split": lb.k, "lb": dict(lb.params), "elastic": dict(elastic.params)}
    return Basis(functions, lb.mass, np.concatenate([lb.eigenvalues, elastic.eigenvalues]), HYBRID_KIND, params)


def split_basis(basis: Basis) -> tuple[Basis, Basis]:
    """(LB part, elastic part) of a hybrid basis made by :func:`combine_bases`."""
    if basis.kind != HYBRID_KIND or "split" not in basis.params:
        raise BasisError(f"expected a hybrid basis (bases.NAME: hybrid), got a {basis.kind} basis")
    s = int(basis.params["split"])
    f, ev = basis.functions, basis.eigenvalues
    return (Basis(f[:, :, :s], basis.mass, ev[:s], "lb", basis.params.get("lb", {})),
            Basis(f[:, :, s:], basis.mass, ev[s:], "elastic", basis.params.get("elastic", {})))
