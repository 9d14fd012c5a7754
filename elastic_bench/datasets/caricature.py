"""The caricature pairs of the paper's Sec. 5.1 (Fig. 5): homerA -> homerB and headA -> headB.

Files (from the authors' release): ``<A>.obj``, ``<B>.obj``; dense ground truth ``gt_<A>_<B>.txt``
with one line per vertex of A holding the corresponding vertex of B (0-based, written as floats such
as ``7.529e+03``); 5 landmarks on A in ``<A>_landmarks.txt`` (one 0-based vertex per line, named in
``<A>_landmarkinfo.txt`` / ``<A>_landmarksInfo.txt``). As in the authors' code, the landmarks on B
are the ground-truth images of A's landmarks.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from elastic_bench.datasets.base import Annotations, FileDataset, PairSpec, check_length, check_range, resolve_pairs
from elastic_bench.core.ground_truth import GroundTruth

CARICATURE_PAIRS = (("homerA", "homerB"), ("headA", "headB"))


class CaricatureDataset(FileDataset):
    def __init__(self, root, pairs: Sequence = CARICATURE_PAIRS, name: str | None = None):
        super().__init__(root, name)
        shapes = sorted({s for p in pairs for s in (p.split() if isinstance(p, str) else p)})
        self._specs = resolve_pairs(pairs, shapes, str(self.root))

    def pair_specs(self) -> list[PairSpec]:
        return self._specs

    def shape_path(self, shape: str) -> Path:
        return self.root / f"{shape}.obj"

    def annotations(self, pair: PairSpec, n_source: int, n_target: int) -> Annotations:
        gt_file = self.root / f"gt_{pair.source}_{pair.target}.txt"
        dense = self.indices(gt_file, base=0, columns=1)
        check_length(dense, n_source, gt_file, f"{pair.source}.obj")
        check_range(dense, n_target, gt_file, f"{pair.target}.obj", base=0)
        landmark_file = self.root / f"{pair.source}_landmarks.txt"
        on_source = check_range(self.indices(landmark_file, base=0, columns=1), n_source, landmark_file,
                                f"{pair.source}.obj", base=0)
        landmarks = np.stack([on_source, dense[on_source]], 1)
        return Annotations(GroundTruth.dense(dense, gt_file.name), landmarks=landmarks)
