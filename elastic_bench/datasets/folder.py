"""A dataset of a user's own meshes in a folder.

Layout (``index_base`` applies to every index file; '#' starts a comment)::

    <root>/pairs.txt                          one pair per line: "<source> <target>" (shape names)
    <root>/meshes/<shape>.off|.obj|.ply|.stl
    <root>/maps/<source>__<target>.txt        ground truth, either one column (dense: line j holds the
                                              target vertex of source vertex j) or two columns
                                              (sparse: "<source vertex> <target vertex>" per line)
    <root>/maps/<source>__<target>.sym.txt    optional symmetric ground truth, same format
    <root>/landmarks/<source>__<target>.txt   optional landmarks: "<source vertex> <target vertex>" per line
    <root>/initial_maps/<source>__<target>.txt  optional initial map: one column, a full source -> target map
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from elastic_bench.datasets.base import (
    Annotations,
    FileDataset,
    PairSpec,
    check_length,
    check_range,
    find_mesh,
    read_table,
    read_pair_list,
)
from elastic_bench.core.ground_truth import GroundTruth, GroundTruthError


class FolderDataset(FileDataset):
    def __init__(self, root, pairs_file: str = "pairs.txt", index_base: int = 0, name: str | None = None):
        super().__init__(root, name)
        if index_base not in (0, 1):
            raise GroundTruthError(f"index_base must be 0 or 1, got {index_base!r}")
        self.pairs_file, self.index_base = pairs_file, index_base
        self._specs: list[PairSpec] | None = None

    def pair_specs(self) -> list[PairSpec]:
        if self._specs is None:
            self._specs = read_pair_list(self.root / self.pairs_file)
        return self._specs

    def shape_path(self, shape: str) -> Path:
        return find_mesh(self.root / "meshes", shape)

    def _pairs_table(self, path: Path, n_source: int, n_target: int, what: str) -> GroundTruth:
        """A one-column dense or two-column sparse correspondence file."""
        n_columns = read_table(path).shape[1]
        base = self.index_base
        if n_columns == 1:
            dense = check_length(self.indices(path, base, columns=1), n_source, path, f"source mesh ({what})")
            return GroundTruth.dense(check_range(dense, n_target, path, "the target mesh", base), path.name)
        if n_columns == 2:
            source = check_range(self.indices(path, base, 0, columns=2), n_source, path, "the source mesh", base)
            target = check_range(self.indices(path, base, 1, columns=2), n_target, path, "the target mesh", base)
            return GroundTruth(source, target, path.name)
        raise GroundTruthError(f"{path}: {n_columns} columns; {what} has one (dense) or two (sparse) columns")

    def annotations(self, pair: PairSpec, n_source: int, n_target: int) -> Annotations:
        maps = self.root / "maps"
        gt = self._pairs_table(maps / f"{pair.name}.txt", n_source, n_target, "ground truth")
        sym_path = maps / f"{pair.name}.sym.txt"
        sym = self._pairs_table(sym_path, n_source, n_target, "symmetric ground truth") if sym_path.is_file() else None
        landmarks = None
        landmark_path = self.root / "landmarks" / f"{pair.name}.txt"
        if landmark_path.is_file():
            base = self.index_base
            landmarks = np.stack([
                check_range(self.indices(landmark_path, base, 0, columns=2), n_source, landmark_path, "the source mesh", base),
                check_range(self.indices(landmark_path, base, 1, columns=2), n_target, landmark_path, "the target mesh", base),
            ], 1)
        initial = None
        init_path = self.root / "initial_maps" / f"{pair.name}.txt"
        if init_path.is_file():
            initial = check_length(self.indices(init_path, self.index_base, columns=1), n_source, init_path, "the source mesh")
            check_range(initial, n_target, init_path, "the target mesh", self.index_base)
        return Annotations(gt, sym, landmarks, initial)
