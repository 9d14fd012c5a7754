"""SCAPE as in the Kim, Lipman and Funkhouser 2011 benchmark: meshes with identical vertex ids.

Files: ``Meshes/meshNNN.off`` (12500 v; every mesh has one pinched vertex); ``Corrs/1.pid``: 36
feature points, rows ``vertex 0 0 0`` (0-based); ``Corrs/1.info``: their names (``k: name``);
``Corrs/1.sym.info``: groups of symmetric features, one group per line.
``ground_truth="identity"`` (default) evaluates at every vertex, with the features (and their
symmetric version) in ``extra_ground_truths``; ``ground_truth="features"`` evaluates at the 36
features with the symmetric features as ``symmetric_ground_truth``. ``pairs``: see
:func:`~elastic_bench.datasets.base.resolve_pairs` (default: mesh000 to every other mesh).
"""

from __future__ import annotations

from pathlib import Path

from elastic_bench.datasets.base import (
    Annotations,
    DatasetError,
    FileDataset,
    PairSpec,
    check_range,
    identity_ground_truth,
    read_groups,
    require_file,
    resolve_pairs,
    symmetry_permutation,
)
from elastic_bench.core.ground_truth import GroundTruth


class SCAPEDataset(FileDataset):
    def __init__(self, root, pairs="reference", ground_truth: str = "identity", name: str | None = None):
        super().__init__(root, name)
        if ground_truth not in ("identity", "features"):
            raise DatasetError(f"ground_truth must be 'identity' or 'features', got {ground_truth!r}")
        self.main_ground_truth = ground_truth
        mesh_dir = self.root / "Meshes"
        if not mesh_dir.is_dir():
            raise DatasetError(f"{mesh_dir}: missing (SCAPE meshes)")
        shapes = sorted(p.stem for p in mesh_dir.glob("*.off"))
        if not shapes:
            raise DatasetError(f"{mesh_dir}: no .off meshes")
        self._specs = resolve_pairs(pairs, shapes, str(self.root))

    def pair_specs(self) -> list[PairSpec]:
        return self._specs

    def shape_path(self, shape: str) -> Path:
        return self.root / "Meshes" / f"{shape}.off"

    def feature_names(self) -> list[str]:
        path = require_file(self.root / "Corrs" / "1.info", "feature names")
        return [line.split(":", 1)[1].strip() for line in path.read_text().splitlines() if ":" in line]

    def annotations(self, pair: PairSpec, n_source: int, n_target: int) -> Annotations:
        identity = identity_ground_truth(n_source, n_target, f"{pair.source} -> {pair.target}")
        pid = self.root / "Corrs" / "1.pid"
        features = check_range(self.indices(pid, base=0, column=0, columns=4), n_source, pid, pair.source, base=0)
        sym_file = self.root / "Corrs" / "1.sym.info"
        perm = symmetry_permutation(read_groups(sym_file), features.size, sym_file)
        truths = {
            "features": GroundTruth(features, features, "SCAPE features (Corrs/1.pid)"),
            "features_symmetric": GroundTruth(features, features[perm], "SCAPE symmetric features (1.sym.info)"),
        }
        if self.main_ground_truth == "features":
            return Annotations(truths.pop("features"), truths.pop("features_symmetric"))
        return Annotations(identity, extra_ground_truths=truths)
