"""SHREC'20 track "shape correspondence with non-isometric deformations" (Dyke, Lai, Rosin et al.
2020), low-resolution models: the paper's Sec. 5.3.2 and Fig. 8.

Layout: ``models/<animal>.obj``; sparse ground truth ``gts/<animal>.mat`` (MATLAB v5) with ``points``
(n x 1 semantic point ids: id 1 is the right eye on every animal, ...) and ``verts`` (n x 1, the
vertex closest to each point, **1-based**); pair lists ``test-sets/test-set<N>.txt``, one
``source,target`` per line. Sets 1-4 are the paper's 20 full-to-full pairs (set 0 is partial-to-full).

Two animals correspond at the ids they share: a pair's ground truth is those ids' vertices, in
increasing id order. Ids that exist on some animals only (horns, humps, the elephant's trunk and
tusks: the dataset's README.gts.txt) drop out of the pairs where the partner lacks them.
The ground truth uses ``verts`` (nearest vertices), as the Kim protocol scores vertex maps.

``landmarks`` (optional): point ids that become the pair's landmarks (both animals must have them);
the shared ids not among them are scored again on their own as ``mean_error@held_out``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import scipy.io

from elastic_bench.datasets.base import (
    Annotations,
    DatasetError,
    FileDataset,
    PairSpec,
    check_range,
    read_indices_array,
    require_file,
)
from elastic_bench.core.ground_truth import GroundTruth, GroundTruthError

TEST_SETS = (1, 2, 3, 4)


def read_points(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(point ids, 0-based vertices) of one animal's ``.mat`` file, ids sorted increasingly."""
    require_file(path, "SHREC'20 ground truth")
    try:
        mat = scipy.io.loadmat(str(path))
    except Exception as exc:  # scipy raises several types for a corrupt file
        raise GroundTruthError(f"{path}: not a readable MATLAB file ({exc})") from exc
    missing = [key for key in ("points", "verts") if key not in mat]
    if missing:
        raise GroundTruthError(f"{path}: has no {missing} (a SHREC'20 ground truth has 'points' and 'verts')")
    ids = np.asarray(mat["points"]).ravel().astype(np.int64)
    verts = read_indices_array(np.asarray(mat["verts"], dtype=float).ravel(), base=1, where=f"{path} verts", entry="row")
    if ids.size != verts.size:
        raise GroundTruthError(f"{path}: {ids.size} point ids but {verts.size} vertices")
    if np.unique(ids).size != ids.size:
        raise GroundTruthError(f"{path}: point ids repeat")
    order = np.argsort(ids)
    return ids[order], verts[order]


class SHREC20Dataset(FileDataset):
    """``test_sets``: which ``test-set<N>.txt`` lists make the pairs (default: 1-4, the paper's 20)."""

    def __init__(self, root, test_sets: Sequence[int] = TEST_SETS, landmarks: Sequence[int] | None = None,
                 name: str | None = None):
        super().__init__(root, name)
        self.landmark_ids = [int(i) for i in (landmarks or [])]
        if len(set(self.landmark_ids)) != len(self.landmark_ids):
            raise DatasetError(f"{self.root}: landmark point ids repeat: {self.landmark_ids}")
        self._groups: dict[str, str] = {}
        self._specs: list[PairSpec] = []
        for number in test_sets:
            for spec in self._read_test_set(int(number)):
                if spec.name not in self._groups:
                    self._groups[spec.name] = f"test set {number}"
                    self._specs.append(spec)

    def _read_test_set(self, number: int) -> list[PairSpec]:
        path = require_file(self.root / "test-sets" / f"test-set{number}.txt", f"SHREC'20 test set {number}")
        specs = []
        for line_number, line in enumerate(path.read_text().splitlines(), 1):
            parts = [p.strip() for p in line.split(",") if p.strip()]
            if not parts:
                continue
            if len(parts) != 2:
                raise DatasetError(f"{path}: line {line_number} should be 'source,target', got {line!r}")
            specs.append(PairSpec(*parts))
        if not specs:
            raise DatasetError(f"{path}: no pairs")
        return specs

    def pair_specs(self) -> list[PairSpec]:
        return self._specs

    def pair_group(self, name: str) -> str:
        """The test set of a pair (``test set 1`` ... ``test set 4``: increasing non-isometry)."""
        self.spec(name)
        return self._groups[name]

    def shape_path(self, shape: str) -> Path:
        return self.root / "models" / f"{shape}.obj"

    def _points(self, shape: str, n: int) -> tuple[np.ndarray, np.ndarray, Path]:
        path = self.root / "gts" / f"{shape}.mat"
        self.record_input(path)
        ids, verts = read_points(path)
        return ids, check_range(verts, n, path, f"mesh {shape}", base=1), path

    def annotations(self, pair: PairSpec, n_source: int, n_target: int) -> Annotations:
        ids1, verts1, file1 = self._points(pair.source, n_source)
        ids2, verts2, file2 = self._points(pair.target, n_target)
        shared, at1, at2 = np.intersect1d(ids1, ids2, assume_unique=True, return_indices=True)
        if shared.size == 0:
            raise GroundTruthError(f"{file1} and {file2} share no point id")
        gt = GroundTruth(verts1[at1], verts2[at2], f"{shared.size} shared point ids of {file1.name}, {file2.name}")
        if not self.landmark_ids:
            return Annotations(gt)
        absent = sorted(set(self.landmark_ids) - set(shared.tolist()))
        if absent:
            raise DatasetError(f"pair {pair.name}: landmark point ids {absent} are not on both animals")
        chosen = np.isin(shared, self.landmark_ids)
        order = np.argsort([self.landmark_ids.index(i) for i in shared[chosen]])
        landmarks = np.stack([verts1[at1][chosen][order], verts2[at2][chosen][order]], axis=1)
        rest = ~chosen
        held_out = GroundTruth(verts1[at1][rest], verts2[at2][rest], f"{int(rest.sum())} shared ids that are not landmarks")
        return Annotations(gt, landmarks=landmarks, extra_ground_truths={"held_out": held_out})
