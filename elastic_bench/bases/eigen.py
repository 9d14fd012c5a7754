"""Deterministic sparse generalized symmetric eigensolver shared by all bases."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla
from threadpoolctl import threadpool_limits

from elastic_bench.core.sparse_factor import SUPERLU_SPD, factorize


def fixed_start_vector(size: int) -> np.ndarray:
    """A deterministic, generic ARPACK starting vector (no zero entries, no symmetry)."""
    return 1.0 + 0.5 * np.sin(np.arange(size) * 1.618033988749895)


def apply_sign_rule(vectors: np.ndarray) -> np.ndarray:
    """Flip each column so that its entry of largest magnitude is positive (in place, returned)."""
    idx = np.argmax(np.abs(vectors), axis=0)
    signs = np.sign(vectors[idx, np.arange(vectors.shape[1])])
    vectors *= np.where(signs == 0, 1.0, signs)
    return vectors


def smallest_eigenpairs(stiffness: sp.spmatrix, mass_diagonal: np.ndarray, k: int, shift: float,
                        backend: str | None = None):
    """The k smallest eigenpairs of ``stiffness x = lambda diag(mass_diagonal) x``.

    Shift-invert around ``shift`` (negative: the stiffness is singular and must not be regularized),
    fixed starting vector, ascending eigenvalues, deterministic signs, M-orthonormal vectors.

    For speed the problem is scaled to the standard problem ``D K D y = lambda y`` with ``D = M^{-1/2}``,
    ``x = D y``, and ``D K D - shift I`` (symmetric positive definite) is factorized by
    :func:`elastic_bench.core.sparse_factor.factorize` (``backend``: SuperLU in symmetric mode, :data:`SUPERLU_SPD`, by
    default; CHOLMOD when asked for); the back-ends agree to round-off.
    BLAS runs single-threaded there: ARPACK's many small level-2 calls lose more to thread synchronization
    than they gain (2-10x slower with two threads on a loaded 2-core machine).
    """
    size = stiffness.shape[0]
    if k >= size:
        raise ValueError(f"asked for {k} eigenpairs of a {size} x {size} problem")
    if shift >= 0:
        raise ValueError(f"the shift must be negative (the stiffness is singular), got {shift}")
    scale = 1.0 / np.sqrt(mass_diagonal)
    scaled = (sp.diags(scale) @ stiffness @ sp.diags(scale)).tocsc()
    with threadpool_limits(limits=1, user_api="blas"):
        factor = factorize(scaled - shift * sp.identity(size, format="csc"), backend, SUPERLU_SPD)
        inverse = sla.LinearOperator((size, size), matvec=factor.solve, matmat=factor.solve, dtype=np.float64)
        values, vectors = sla.eigsh(scaled, k=k, sigma=shift, which="LM", OPinv=inverse, v0=fixed_start_vector(size))
    vectors *= scale[:, None]
    order = np.argsort(values)
    return values[order], apply_sign_rule(vectors[:, order])
