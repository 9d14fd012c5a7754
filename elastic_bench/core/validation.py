"""Every boundary check of the framework, in one place: index arrays, vertex maps, basis sizes and the
conditioning of a reduced mass (paper Eq. 4 needs M_k = Phi_k^T M Phi_k invertible).

Each check raises the caller's error class (``error=``), so a user sees the error type of the module
whose input was wrong (``GeodesicError``, ``EvaluationError``, ``BasisError``, ...) with one message
format everywhere. This module imports nothing of ours, so every module may use it.
"""

from __future__ import annotations

import numpy as np

WRONG_BASE = "(wrong index base or wrong mesh?)"


def index_array(values, what: str, error: type[Exception] = ValueError, integral_floats: bool = False) -> np.ndarray:
    """``values`` as a 1-d int64 array, or ``error`` naming ``what``. ``integral_floats`` also accepts
    finite floats with integer values (e.g. a map read by ``np.loadtxt``)."""
    arr = np.asarray(values)
    if arr.ndim != 1:
        raise error(f"{what}: expected a 1-d array of indices, got shape {arr.shape}")
    if arr.size and not np.issubdtype(arr.dtype, np.integer):
        integral = integral_floats and np.issubdtype(arr.dtype, np.floating) and np.all(np.isfinite(arr)) \
            and np.all(arr == np.round(arr))
        if not integral:
            raise error(f"{what}: entries must be integer indices, got dtype {arr.dtype}")
    return arr.astype(np.int64, copy=False)


def check_index_range(indices: np.ndarray, n: int, what: str, owner: str, error: type[Exception] = ValueError,
                      unit: str = "vertices", hint: str = WRONG_BASE) -> np.ndarray:
    """Raise ``error`` unless every id in ``indices`` lies in [0, n), ``owner`` (e.g. "the target") having
    n ``unit``; returns ``indices``."""
    if indices.size and (indices.min() < 0 or indices.max() >= n):
        raise error(f"{what}: indices span [{indices.min()}, {indices.max()}] but {owner} has {n} {unit} {hint}".rstrip())
    return indices


def vertex_map(p2p, n_target: int, n_source: int | None = None, what: str = "vertex map",
               error: type[Exception] = ValueError, integral_floats: bool = False) -> np.ndarray:
    """A vertex map S1 -> S2 as an int64 array: one target vertex per source vertex (when ``n_source``
    is given), each in [0, n_target)."""
    arr = index_array(p2p, what, error, integral_floats)
    if n_source is not None and arr.size != n_source:
        raise error(f"{what}: expected one target vertex per source vertex ({n_source}), got {arr.size} entries")
    return check_index_range(arr, n_target, what, "the target", error)


def check_distinct(indices: np.ndarray, what: str, error: type[Exception] = ValueError) -> np.ndarray:
    """Raise ``error`` when an id appears twice in ``indices`` (landmarks must be distinct)."""
    values, counts = np.unique(indices, return_counts=True)
    if (counts > 1).any():
        raise error(f"{what}: index {int(values[counts > 1][0])} is given {int(counts.max())} times; they must be distinct")
    return indices


def landmark_pairs(landmarks, n_source: int, n_target: int, what: str, error: type[Exception] = ValueError,
                   distinct: bool = False) -> np.ndarray:
    """Landmarks as (L, 2) int64 rows (source vertex, target vertex), L >= 1, each column in its mesh's range
    and, with ``distinct``, no vertex used twice on a side."""
    lm = np.asarray(landmarks)
    if lm.ndim != 2 or lm.shape[1] != 2 or lm.shape[0] == 0:
        raise error(f"{what}: landmarks must be (L, 2) rows (source vertex, target vertex), got shape {lm.shape}")
    for column, (side, n) in enumerate((("source", n_source), ("target", n_target))):
        ids = check_index_range(index_array(lm[:, column], f"{what}: {side} landmarks", error), n,
                                f"{what}: {side} landmarks", f"the {side}", error)
        if distinct:
            check_distinct(ids, f"{what}: {side} landmarks", error)
    return lm.astype(np.int64)


def check_k(k: int, source, target, who: str, error: type[Exception] = ValueError, kind: str = "") -> None:
    """Raise ``error`` when a stage asks for more functions than the source or target basis has (a
    basis has ``k`` and ``kind``; ``kind`` prefixes its name, e.g. "orthonormalized ")."""
    for label, basis in (("source", source), ("target", target)):
        if k > basis.k:
            raise error(f"{who}: k={k} exceeds the {basis.k} functions of the {label} {kind}{basis.kind} basis")


def check_bases(source, target, k: int, who: str, error: type[Exception] = ValueError) -> None:
    """:func:`check_k`, and the same number of channels on both sides (a functional map needs bases of the
    same kind: scalar with scalar, vector-valued with vector-valued)."""
    check_k(k, source, target, who, error)
    if source.n_channels != target.n_channels:
        raise error(f"{who}: source and target bases have {source.n_channels} and {target.n_channels} channels; "
                    "a functional map needs bases of the same kind")


def condition_number(gram: np.ndarray) -> float:
    """Spectral condition number of a symmetric matrix (inf if it is not positive definite)."""
    eig = np.linalg.eigvalsh(gram)
    return float(eig[-1] / eig[0]) if eig[0] > 0 else np.inf


def check_reduced_mass(gram: np.ndarray, name: str, max_condition: float, error: type[Exception] = ValueError) -> float:
    """The condition number of the reduced mass ``gram`` (k, k); raise ``error`` when it is rank deficient
    or above ``max_condition``, naming k and the largest usable k (leading blocks of a positive
    semidefinite matrix have non-decreasing condition numbers, so a bisection finds it)."""
    k = gram.shape[0]
    cond = condition_number(gram)
    if cond <= max_condition:
        return cond
    lo, hi = 0, k
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if condition_number(gram[:mid, :mid]) <= max_condition:
            lo = mid
        else:
            hi = mid - 1
    state = "rank deficient (not positive definite)" if not np.isfinite(cond) else f"ill-conditioned (condition number {cond:.3g})"
    raise error(
        f"the reduced mass of the {name} at k={k} is {state}; limit {max_condition:.1g}: "
        f"its functions are numerically dependent. Use k <= {lo} or a larger max_condition."
    )
