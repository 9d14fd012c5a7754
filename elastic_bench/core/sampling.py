"""Farthest-point sampling of vertex sets (landmarks of the synthetic pairs, Smooth Shells' samples)."""

from __future__ import annotations

import numpy as np


def farthest_points(vertices: np.ndarray, candidates: np.ndarray, k: int) -> np.ndarray:
    """Positions in ``candidates`` of k farthest-point samples (Euclidean), starting from the first."""
    chosen = [0]
    distance = np.linalg.norm(vertices[candidates] - vertices[candidates[0]], axis=1)
    for _ in range(1, min(k, candidates.size)):
        chosen.append(int(np.argmax(distance)))
        distance = np.minimum(distance, np.linalg.norm(vertices[candidates] - vertices[candidates[chosen[-1]]], axis=1))
    return np.array(chosen)
