"""What flows between the stages of a method: the pair's inputs and a correspondence."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from elastic_bench.core.ground_truth import GroundTruth
from elastic_bench.core.mesh import Mesh


@dataclass(frozen=True)
class PairInputs:
    """Everything an initializer may use about a pair besides the bases.

    ``landmarks``: (L, 2) rows (source vertex, target vertex). ``initial_map``: a source -> target
    vertex map shipped with the data. ``ground_truth``: only initializers built for ablations
    (ground-truth projection, noisy ground truth) may read it.
    """

    name: str
    source: Mesh
    target: Mesh
    landmarks: np.ndarray | None = None
    initial_map: np.ndarray | None = None
    ground_truth: GroundTruth | None = None


@dataclass
class Correspondence:
    """A vertex map ``p2p`` (S1 -> S2, the common currency), optionally the functional map C12 it
    came from with the basis it lives in (``fmap_basis``: the source basis' :attr:`Basis.tag`; a later
    stage reuses the map only in that same basis), and a per-iteration history (k, time, ...)."""

    p2p: np.ndarray
    fmap: np.ndarray | None = None
    fmap_basis: str | None = None
    history: list[dict] = field(default_factory=list)

    @property
    def k(self) -> int | None:
        """The size the next stage starts from: its functional map's, else the last ``k`` its stage
        reported in the history, else None (a vertex map without a size, e.g. read from a file)."""
        if self.fmap is not None:
            return int(self.fmap.shape[0])
        sizes = [entry["k"] for entry in self.history if entry.get("k") is not None]
        return int(sizes[-1]) if sizes else None
