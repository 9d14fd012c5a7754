"""Ground-truth-free residuals of a map, for choosing among candidate maps of one pair (the automatic
hybrid rule, :class:`elastic_bench.methods.refine.auto.AutoHybrid`).

- **Coverage**: the share of the target's area (lumped mass) that the vertex map hits. A map that
  collapses a region (many source vertices onto few target vertices) covers little.
- **Round trip** (bijectivity): the map S1 -> S2 and the map S2 -> S1 from the same pair of point sets
  (the two directions of one nearest-neighbour search), composed; how far each source vertex comes back
  from itself, measured in a fixed embedding of the source (its first LB functions, the same for every
  candidate) and divided by the mean distance between random source vertices in that embedding.
"""

from __future__ import annotations

import numpy as np

from elastic_bench.core.knn import nearest_neighbors


def coverage(p2p: np.ndarray, target_mass: np.ndarray) -> float:
    """Share of the target's area at the vertices hit by ``p2p`` (1: every vertex hit)."""
    return float(target_mass[np.unique(p2p)].sum() / target_mass.sum())


def round_trip(queries: np.ndarray, points: np.ndarray, p2p: np.ndarray, source_embedding: np.ndarray,
               backend: str = "auto", samples: int = 2000, seed: int = 0) -> float:
    """Relative round-trip residual of the vertex map ``p2p`` = NN(queries -> points): with
    ``back`` = NN(points -> queries), mean_j |E[j] - E[back[p2p[j]]]| / mean |E[a] - E[b]| over random pairs
    (a, b) of source vertices (``E = source_embedding``, (n1, d)). 0: the two directions invert each other."""
    back = nearest_neighbors(points, queries, backend=backend)
    residual = np.linalg.norm(source_embedding - source_embedding[back[p2p]], axis=1).mean()
    rng = np.random.default_rng(seed)
    a, b = rng.integers(0, len(source_embedding), (2, samples))
    scale = np.linalg.norm(source_embedding[a] - source_embedding[b], axis=1).mean()
    return float(residual / scale) if scale > 0 else 0.0


RULES = ("combined", "coverage", "round_trip")


def rule_score(rule: str, coverage_value: float, round_trip_value: float) -> float:
    """Lower is better. ``combined`` = (1 - coverage) + round trip (both unitless, in [0, ~1])."""
    if rule == "coverage":
        return 1.0 - coverage_value
    if rule == "round_trip":
        return round_trip_value
    if rule == "combined":
        return (1.0 - coverage_value) + round_trip_value
    raise ValueError(f"rule must be one of {RULES}, got {rule!r}")
