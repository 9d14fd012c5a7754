"""The cat/lion pair of the paper's Fig. 6: the lion is the source, the cat the target (the authors'
initial map goes lion -> cat).

Files: ``lion-00.off`` (5000 v), ``cat-00.off`` (7207 v), all indices 0-based:
``lion2cat`` (one line per lion vertex -> cat vertex: an approximate dense ground truth, from pyFM's
examples); ``lion_markers.txt`` / ``cat_markers.txt`` (55 vertex ids each on one line, k-th entries
correspond: Sumner and Popovic's deformation-transfer markers, a sparse ground truth);
``lion_cat_initMap.txt`` (the authors' lion -> cat initial map, not a ground truth);
``landmarks.txt`` (20 rows ``cat_vertex lion_vertex``, turned into (lion, cat) landmark rows).

``ground_truth`` picks the main ground truth (``"lion2cat"`` or ``"markers"``); the other one is
in ``extra_ground_truths``. There is no symmetric ground truth.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from elastic_bench.datasets.base import (
    Annotations,
    DatasetError,
    FileDataset,
    PairSpec,
    check_length,
    check_range,
)
from elastic_bench.core.ground_truth import GroundTruth, GroundTruthError

GROUND_TRUTHS = ("lion2cat", "markers")


class CatLionDataset(FileDataset):
    def __init__(self, root, ground_truth: str = "lion2cat", source: str = "lion-00", target: str = "cat-00",
                 name: str | None = None):
        super().__init__(root, name)
        if ground_truth not in GROUND_TRUTHS:
            raise DatasetError(f"ground_truth must be one of {GROUND_TRUTHS}, got {ground_truth!r}")
        self.main_ground_truth = ground_truth
        self._spec = PairSpec(source, target)

    def pair_specs(self) -> list[PairSpec]:
        return [self._spec]

    def shape_path(self, shape: str) -> Path:
        return self.root / f"{shape}.off"

    def _markers(self, animal: str, n: int) -> np.ndarray:
        path = self.root / f"{animal}_markers.txt"
        return check_range(self.indices(path, base=0, row=True), n, path, f"{animal} mesh", base=0)

    def annotations(self, pair: PairSpec, n_source: int, n_target: int) -> Annotations:
        dense_file = self.root / "lion2cat"
        dense = check_length(self.indices(dense_file, base=0, columns=1), n_source, dense_file, f"{pair.source}.off")
        check_range(dense, n_target, dense_file, f"{pair.target}.off", base=0)
        lion, cat = self._markers("lion", n_source), self._markers("cat", n_target)
        if lion.size != cat.size:
            raise GroundTruthError(f"{self.root}: {lion.size} lion markers but {cat.size} cat markers")
        truths = {
            "lion2cat": GroundTruth.dense(dense, "lion2cat (approximate dense)"),
            "markers": GroundTruth(lion, cat, "lion/cat markers (Sumner)"),
        }
        init_file = self.root / "lion_cat_initMap.txt"
        initial = check_length(self.indices(init_file, base=0, columns=1), n_source, init_file, f"{pair.source}.off")
        check_range(initial, n_target, init_file, f"{pair.target}.off", base=0)
        landmark_file = self.root / "landmarks.txt"
        cat_side = check_range(self.indices(landmark_file, base=0, column=0, columns=2), n_target, landmark_file,
                               f"{pair.target}.off (column 1)", base=0)
        lion_side = check_range(self.indices(landmark_file, base=0, column=1, columns=2), n_source, landmark_file,
                                f"{pair.source}.off (column 2)", base=0)
        main = truths.pop(self.main_ground_truth)
        return Annotations(main, landmarks=np.stack([lion_side, cat_side], 1), initial_map=initial,
                           extra_ground_truths=truths)

