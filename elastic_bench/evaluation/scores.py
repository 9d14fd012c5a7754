"""Statistics of per-point errors, the Kim et al. (2011) protocol's curves and tables (paper Sec. 5, Fig. 7):
the fraction of errors <= t over a threshold grid, the fraction of pairs whose median is <= t, the area
under a curve normalized to [0, 1] over the grid, and the symmetry-aware score (per map, the better of
the errors against the ground truth and against its left-right symmetric version). Pure functions of
error arrays; the errors themselves come from :mod:`elastic_bench.evaluation.evaluate`. Tables record the geodesic
backend that measured them."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd


class EvaluationError(ValueError):
    """A map or ground truth that cannot be evaluated (wrong length, indices out of range)."""


def default_thresholds(stop: float = 0.25, num: int = 101, start: float = 0.0) -> np.ndarray:
    """The threshold grid of the error curves: ``num`` evenly spaced values in [start, stop]."""
    if not (num >= 2 and stop > start >= 0):
        raise EvaluationError(f"thresholds need num >= 2 and stop > start >= 0, got {start}, {stop}, {num}")
    return np.linspace(start, stop, num)


def symmetric_aware(errors: np.ndarray, symmetric_errors: np.ndarray | None) -> np.ndarray:
    """The per-map better of the direct and the symmetric errors (lower mean); direct if no symmetric."""
    if symmetric_errors is None or np.mean(errors) <= np.mean(symmetric_errors):
        return errors
    return symmetric_errors


def cumulative_curve(errors, thresholds) -> np.ndarray:
    """Fraction of ``errors`` that are <= each threshold."""
    errors = np.sort(np.asarray(errors, dtype=float).ravel())
    if errors.size == 0:
        raise EvaluationError("no errors to make a curve from")
    return np.searchsorted(errors, np.asarray(thresholds, dtype=float), side="right") / errors.size


def area_under_curve(errors, thresholds) -> float:
    """Area under the cumulative curve divided by the threshold range: 1 for a perfect map."""
    thresholds = np.asarray(thresholds, dtype=float)
    return float(np.trapezoid(cumulative_curve(errors, thresholds), thresholds) / (thresholds[-1] - thresholds[0]))


def summarize(errors, thresholds, backend=None) -> dict:
    """Scalar summary of one map's errors: points, mean, median, max, AUC (and the backend name)."""
    errors = np.asarray(errors, dtype=float)
    out = {
        "n_points": int(errors.size),
        "mean_error": float(errors.mean()),
        "median_error": float(np.median(errors)),
        "max_error": float(errors.max()),
        "auc": area_under_curve(errors, thresholds),
    }
    if backend is not None:
        out["geodesics"] = _backend_name(backend)
    return out


def pairs_frame(
    errors_by_pair: Mapping[str, np.ndarray],
    thresholds,
    backend,
    symmetric_errors_by_pair: Mapping[str, np.ndarray | None] | None = None,
) -> pd.DataFrame:
    """One row per pair with :func:`summarize`'s columns, plus ``mean_error_symmetric_aware`` and
    ``median_error_symmetric_aware`` where symmetric errors are given."""
    rows = []
    for pair, errors in errors_by_pair.items():
        row = {"pair": pair, **summarize(errors, thresholds, backend)}
        sym = (symmetric_errors_by_pair or {}).get(pair)
        if sym is not None:
            best = symmetric_aware(errors, sym)
            row["mean_error_symmetric_aware"] = float(best.mean())
            row["median_error_symmetric_aware"] = float(np.median(best))
        rows.append(row)
    return pd.DataFrame(rows)


def curves_frame(errors_by_pair: Mapping[str, np.ndarray], thresholds, backend) -> pd.DataFrame:
    """Long table (curve, threshold, fraction, geodesics): ``cumulative`` pools every point of every pair
    (Fig. 7 left); ``pair_median`` is the fraction of pairs whose median error is <= t (Fig. 7 right)."""
    thresholds = np.asarray(thresholds, dtype=float)
    pooled = np.concatenate([np.asarray(e, dtype=float) for e in errors_by_pair.values()])
    medians = np.array([np.median(e) for e in errors_by_pair.values()])
    frames = [
        pd.DataFrame({"curve": curve, "threshold": thresholds, "fraction": cumulative_curve(values, thresholds)})
        for curve, values in (("cumulative", pooled), ("pair_median", medians))
    ]
    return pd.concat(frames, ignore_index=True).assign(geodesics=_backend_name(backend))


def _backend_name(backend) -> str:
    return backend if isinstance(backend, str) else getattr(backend, "name", type(backend).__name__)
