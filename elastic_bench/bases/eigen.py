"""Deterministic sparse generalized symmetric eigensolver shared by all bases.

Two solvers of the shift-inverted problem: ARPACK's implicitly restarted Lanczos (``"arpack"``, the default, every
committed result), and ``"lanczos"``: a plain Lanczos run with partial reorthogonalization (Simon, *The Lanczos
algorithm with partial reorthogonalization*, Math. Comp. 42, 1984: the loss of orthogonality is estimated by the
omega recurrence, and the new vector is reorthogonalized, twice over and at two consecutive steps, only when the
estimate exceeds sqrt(eps)), stopped as soon as the wanted Ritz values have converged, then a Rayleigh-Ritz step on
the whole Krylov basis in the operator's space, computed from the recorded Lanczos relation (no further solves) and
the Gram matrix of the basis. It needs the same number of solves as ARPACK and less orthogonalization (results/knn_screen).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la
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


SOLVERS = ("arpack", "lanczos")
_EPS = np.finfo(np.float64).eps


def _asymmetry(apply, n: int) -> float:
    """|y^T A x - x^T A y| / (||x|| ||y|| ||A x||) for two fixed vectors: how far the computed operator (a
    factorization's solve) is from symmetric, relative to its size; 2 applications."""
    x, y = np.cos(np.arange(n) * 0.7548776662466927), np.sin(np.arange(n) * 0.5698402909980532 + 0.3)
    ax, ay = apply(x), apply(y)
    return abs(y @ ax - x @ ay) / (np.linalg.norm(x) * np.linalg.norm(y) * max(np.linalg.norm(ax), np.linalg.norm(ay)) / np.linalg.norm(x))


def lanczos_largest(apply, v0: np.ndarray, k: int, tol: float = 1e-12, max_steps: int | None = None,
                    check_every: int = 8, residual_tol: float | None = None):
    """The k largest eigenpairs of the symmetric positive definite operator ``apply`` (a function of a vector),
    from the start vector ``v0``: (values ascending, vectors (n, k) orthonormal), or None when they have not
    converged within ``max_steps`` Lanczos steps (default 3k + 60). Lanczos with partial reorthogonalization
    (module docstring), stopped when every wanted Ritz value's residual estimate |beta_m s_mi| is at most ``tol``
    times the value (checked every ``check_every`` steps). The omega recurrence's rounding term is the larger of
    2 eps and 4 times the operator's measured asymmetry (:func:`_asymmetry`: SuperLU's solves are about 100 times
    further from symmetric than eps, and with 2 eps orthogonality was lost unnoticed). The result is checked: the
    basis must have stayed semi-orthogonal (Gram matrix within 1e-6 of the identity) and every Ritz pair's residual
    from the Lanczos relation at most ``residual_tol`` times its value (default: 1e-9, or 1e4 times the rounding term
    where the operator is further from symmetric, whose own asymmetry bounds what a symmetric Rayleigh-Ritz step
    can reach: 9e-9 with SuperLU on FAUST 5k, 9e-11 with CHOLMOD); else None."""
    n = v0.size
    noise = max(2.0 * _EPS, 4.0 * _asymmetry(apply, n))
    residual_tol = max(1e-9, 1e4 * noise) if residual_tol is None else residual_tol
    max_steps = min(n - 1, max_steps or 3 * k + 60)
    basis = np.empty((max_steps + 1, n))
    relation = np.zeros((max_steps + 1, max_steps))  # apply(V_m) = V_{m+1} relation, reorthogonalization included
    alpha, beta = np.zeros(max_steps), np.zeros(max_steps)
    basis[0] = v0 / np.linalg.norm(v0)
    omega_prev, omega = np.zeros(0), np.ones(1)  # estimates of v_{j-1}^T v_i and v_j^T v_i
    norm, again, steps = 0.0, False, 0
    for j in range(max_steps):
        w = apply(basis[j])
        if j:
            w -= beta[j - 1] * basis[j - 1]
            relation[j - 1, j] = beta[j - 1]
        alpha[j] = a = w @ basis[j]
        w -= a * basis[j]
        relation[j, j] = a
        b = np.linalg.norm(w)
        norm = max(norm, abs(a) + b + (beta[j - 1] if j else 0.0))
        new = np.empty(j + 1)  # estimates of v_{j+1}^T v_i, i <= j (Simon's recurrence, rounding terms bounded above)
        if j:
            terms = beta[:j] * omega[1:j + 1] + (alpha[:j] - a) * omega[:j] - beta[j - 1] * omega_prev[:j]
            terms[1:] += beta[:j - 1] * omega[:j - 1]
            new[:j] = (terms + np.sign(terms) * noise * norm) / b
        new[j] = noise * norm / b
        if again or np.abs(new).max() > np.sqrt(_EPS):
            for _ in range(2):  # classical Gram-Schmidt twice: orthogonal to working precision
                h = basis[:j + 1] @ w
                w -= h @ basis[:j + 1]
                relation[:j + 1, j] += h
            b = np.linalg.norm(w)
            new[:] = _EPS
            again = not again  # and the next vector too
        if b <= _EPS * norm:  # an invariant subspace: the Krylov space holds no more
            steps = j + 1
            break
        beta[j] = b
        relation[j + 1, j] = b
        basis[j + 1] = w / b
        omega_prev, omega = omega, np.r_[new, 1.0]
        steps = j + 1
        if steps >= k + 10 and (steps - k) % check_every == 0:
            theta, s = la.eigh_tridiagonal(alpha[:steps], beta[:steps - 1], select="i", select_range=(steps - k, steps - 1))
            if (np.abs(b * s[-1]) <= tol * theta).all():
                break
    else:
        return None
    if steps < k:
        return None
    # Rayleigh-Ritz on span(V_m): (V_m^T A V_m) z = theta (V_m^T V_m) z with V_m^T A V_m = (V_m^T V_{m+1}) relation
    m = steps
    gram = basis[:m] @ basis[:m + 1].T
    projected = gram @ relation[:m + 1, :m]
    projected = (projected + projected.T) / 2.0
    if np.abs(gram[:, :m] - np.eye(m)).max() > 1e-6:
        return None
    theta, z = la.eigh(projected, (gram[:, :m] + gram[:, :m].T) / 2.0, subset_by_index=(m - k, m - 1))
    applied = basis[:m + 1].T @ (relation[:m + 1, :m] @ z)  # the operator applied to the Ritz vectors
    if (np.linalg.norm(applied - (basis[:m].T @ z) * theta, axis=0) > residual_tol * theta).any():
        return None
    # purified (Ericsson and Ruhe 1980): A x / theta, one more application for free, damps the components of the
    # operator's small eigenvalues (the stiff modes); then orthonormal again (a change of the order of the residuals)
    vectors = applied / theta
    return theta, vectors @ la.inv(la.cholesky(vectors.T @ vectors))


def smallest_eigenpairs(stiffness: sp.spmatrix, mass_diagonal: np.ndarray, k: int, shift: float,
                        backend: str | None = None, solver: str = "arpack"):
    """The k smallest eigenpairs of ``stiffness x = lambda diag(mass_diagonal) x``.

    Shift-invert around ``shift`` (negative: the stiffness is singular and must not be regularized),
    fixed starting vector, ascending eigenvalues, deterministic signs, M-orthonormal vectors.

    For speed the problem is scaled to the standard problem ``D K D y = lambda y`` with ``D = M^{-1/2}``,
    ``x = D y``, and ``D K D - shift I`` (symmetric positive definite) is factorized by
    :func:`elastic_bench.core.sparse_factor.factorize` (``backend``: SuperLU in symmetric mode, :data:`SUPERLU_SPD`, by
    default; CHOLMOD when asked for); the back-ends agree to round-off. ``solver``: ``"arpack"`` (the default) or
    ``"lanczos"`` (:func:`lanczos_largest` on the inverse; ARPACK if it has not converged), see the module docstring;
    the two agree to round-off too.
    BLAS runs single-threaded there: ARPACK's many small level-2 calls lose more to thread synchronization
    than they gain (2-10x slower with two threads on a loaded 2-core machine).
    """
    size = stiffness.shape[0]
    if k >= size:
        raise ValueError(f"asked for {k} eigenpairs of a {size} x {size} problem")
    if shift >= 0:
        raise ValueError(f"the shift must be negative (the stiffness is singular), got {shift}")
    if solver not in SOLVERS:
        raise ValueError(f"unknown eigensolver {solver!r}; choose one of {SOLVERS}")
    scale = 1.0 / np.sqrt(mass_diagonal)
    scaled = (sp.diags(scale) @ stiffness @ sp.diags(scale)).tocsc()
    with threadpool_limits(limits=1, user_api="blas"):
        factor = factorize(scaled - shift * sp.identity(size, format="csc"), backend, SUPERLU_SPD)
        found = lanczos_largest(factor.solve, fixed_start_vector(size), k) if solver == "lanczos" else None
        if found is not None:
            values, vectors = shift + 1.0 / found[0], found[1]
        else:
            inverse = sla.LinearOperator((size, size), matvec=factor.solve, matmat=factor.solve, dtype=np.float64)
            values, vectors = sla.eigsh(scaled, k=k, sigma=shift, which="LM", OPinv=inverse, v0=fixed_start_vector(size))
    vectors *= scale[:, None]
    order = np.argsort(values)
    return values[order], apply_sign_rule(vectors[:, order])
