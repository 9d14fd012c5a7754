"""Factorizations of sparse symmetric positive definite matrices: the one place for the optional back-ends.

``superlu``: scipy's SuperLU, always there, the default. ``cholmod``: CHOLMOD's supernodal Cholesky through
scikit-sparse (the ``fast`` extra; it builds against SuiteSparse, Debian's ``libsuitesparse-dev``), chosen
with ``$ELASTIC_BENCH_FACTOR=cholmod`` or a ``backend=`` argument. The two agree to round-off (eigenpairs
within 1e-10 relative in the eigenvalues and 1e-7 in the functions, tested), not bit for bit, and ZoomOut
amplifies such differences on hard pairs (FAUST tr_reg_002 -> 007: elastic vertex maps equal on 47% of
the vertices, LB on 97%), so SuperLU stays the default: the committed error curves were made with it.
"""

from __future__ import annotations

import importlib.util
import os
import warnings
from dataclasses import dataclass
from typing import Callable

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla

BACKENDS = ("cholmod", "superlu")
# SuperLU's settings for a symmetric positive definite matrix: minimum-degree ordering of A + A^T and no
# pivoting, in symmetric mode; far less fill than the default LU with partial pivoting (4 to 7 times faster
# on RHM's embedding step on FAUST 5k, the same solution to 1e-14).
SUPERLU_SPD = {"permc_spec": "MMD_AT_PLUS_A", "diag_pivot_thresh": 0.0, "options": {"SymmetricMode": True}}
ENV_VAR = "ELASTIC_BENCH_FACTOR"
DEFAULT = "superlu"


class FactorError(ValueError):
    """An unknown or unavailable back-end."""


def _importable(backend: str) -> bool:
    if backend == "cholmod":
        try:
            return importlib.util.find_spec("sksparse.cholmod") is not None
        except (ImportError, ValueError):  # ValueError: blocked in sys.modules
            return False
    return backend == "superlu"


def available_backends() -> tuple[str, ...]:
    """The back-ends that can run here, fastest first (the default is ``superlu`` all the same)."""
    return tuple(b for b in BACKENDS if _importable(b))


def resolve_backend(backend: str | None = None) -> str:
    """``backend``, else ``$ELASTIC_BENCH_FACTOR``, else ``superlu``; unknown or not installed is an error."""
    name = backend or os.environ.get(ENV_VAR) or DEFAULT
    if name not in BACKENDS:
        raise FactorError(f"unknown sparse factorization back-end {name!r}; choose one of {BACKENDS}")
    if not _importable(name):
        raise FactorError(f"the sparse factorization back-end {name!r} is not installed "
                          "(pip install 'elastic_bench[fast]' needs SuiteSparse, e.g. apt-get install libsuitesparse-dev)")
    return name


def default_backend() -> str:
    """The back-end a factorization without ``backend=`` uses now."""
    return resolve_backend(None)


@dataclass(frozen=True)
class Factor:
    """A factorized matrix: ``solve(b)`` for b of shape (n,) or (n, m); ``backend`` names who factorized it."""

    solve: Callable[[np.ndarray], np.ndarray]
    backend: str
    shape: tuple[int, int]


def _cholmod(matrix: sp.csc_matrix) -> Callable | None:
    from sksparse.cholmod import CholmodNotPositiveDefiniteError, cholesky

    try:
        factor = cholesky(matrix)  # CHOLMOD's default ordering: the better of AMD and METIS, deterministic
    except CholmodNotPositiveDefiniteError:
        return None
    return factor.solve_A


def factorize(matrix: sp.spmatrix, backend: str | None = None, superlu: dict | None = None) -> Factor:
    """Factorize the symmetric positive definite ``matrix`` for repeated solves.

    ``superlu`` holds the call site's keyword arguments of :func:`scipy.sparse.linalg.splu` (ordering,
    pivoting), used when SuperLU factorizes. CHOLMOD picks LL^T (supernodal) or LDL^T (simplicial) by the
    fill; a matrix that its LL^T finds not positive definite (round-off on a nearly singular one) is
    factorized by SuperLU instead, with a warning.
    """
    name = resolve_backend(backend)
    matrix = sp.csc_matrix(matrix)
    if matrix.shape[0] != matrix.shape[1]:
        raise FactorError(f"cannot factorize a non-square {matrix.shape[0]} x {matrix.shape[1]} matrix")
    if name == "cholmod":
        solve = _cholmod(matrix)
        if solve is not None:
            return Factor(solve, "cholmod", matrix.shape)
        warnings.warn(f"CHOLMOD: the {matrix.shape[0]} x {matrix.shape[0]} matrix is not numerically positive "
                      "definite; factorizing it with SuperLU instead", RuntimeWarning, stacklevel=2)
    lu = sla.splu(matrix, **(superlu or {}))
    return Factor(lu.solve, "superlu", matrix.shape)
