"""BCICP collections (Ren et al. 2018): FAUST and TOSCA remeshed to ~5k vertices, or any other
collection in the same layout (e.g. TOSCA non-isometric).

Layout: ``<root>/<pairs_file>`` (one ``A B`` pair per line), meshes ``<root>/<mesh_dir>/<shape>.off``,
ground truth ``<root>/<corres_dir>/<shape>.vts`` (1-based): line k of ``A.vts`` and line k of
``B.vts`` are corresponding vertices (both tied to a common template). ``<shape>.sym.vts`` is the
left-right symmetric version: ``A.vts`` against ``B.sym.vts`` is the symmetric ground truth.
TOSCA's ``.vts`` files are valid within a class only (``cat0`` with ``cat3``, not with ``dog2``):
``within_class=True`` rejects pairs across classes (a class is the shape name less its trailing digits).
``pairs`` (a list of ``[A, B]`` or ``"A B"``, or ``all``/``ordered``) replaces the pair list file, e.g. for
pairs outside the test set (parameter tuning) or another protocol's pairs.

Published maps (``maps=NAME``): ``<root>/<mesh_dir>/maps/<NAME>/<A>_<B>.map``, one line per vertex of A
giving its vertex on B, as the BCICP dataset ships its initial and final maps (``WKSini_direct``,
``WKSini_symm``, ``BIM``, ``PMF`` ...). They become the pair's ``initial_map``: ``init=file_map`` starts
from them, ``method=published`` scores them. Index base: ``maps_index_base``, or by default 0 for
``BIM*`` folders and 1 for the others (the dataset's conventions); out-of-range, NaN (PMF leaves
unmatched vertices empty), non-integral entries and a wrong length are errors naming the file.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from elastic_bench.datasets.base import (
    Annotations,
    DatasetError,
    FileDataset,
    PairSpec,
    check_range,
    corresponding_points,
    read_pair_list,
    resolve_pairs,
    read_table,
    require_file,
)
from elastic_bench.core.ground_truth import GroundTruth, GroundTruthError


def shape_class(shape: str) -> str:
    """``"centaur3"`` -> ``"centaur"``."""
    return re.sub(r"\d+$", "", shape)


class BCICPDataset(FileDataset):
    """A BCICP ``.vts`` collection; ``classes`` keeps only pairs whose shapes are of those classes.
    ``landmarks`` (optional): template points (0-based lines of the ``.vts`` files) that become the pairs'
    landmarks, ground-truth correspondences for methods that need landmarks (e.g. ``method=lab``)."""

    def __init__(
        self,
        root,
        pairs_file: str = "test_pairs.txt",
        mesh_dir: str = "vtx_5k",
        corres_dir: str = "vtx_5k/corres",
        within_class: bool = False,
        classes: Sequence[str] | None = None,
        symmetric: bool = True,
        maps: str | None = None,
        maps_index_base: int | None = None,
        pairs: Sequence | None = None,
        name: str | None = None,
        landmarks: Sequence[int] | None = None,
    ):
        super().__init__(root, name)
        self.landmark_lines = None if landmarks is None else np.asarray([int(i) for i in landmarks], dtype=np.int64)
        if maps_index_base not in (None, 0, 1):
            raise DatasetError(f"maps_index_base must be 0, 1 or null (by folder name), got {maps_index_base!r}")
        self.maps, self.maps_index_base = maps, maps_index_base
        self.pairs_file, self.mesh_dir, self.corres_dir = pairs_file, mesh_dir, corres_dir
        self.within_class, self.symmetric = within_class, symmetric
        self.classes = None if classes is None else [str(c) for c in classes]
        self.pairs = pairs
        self._specs: list[PairSpec] | None = None

    def shapes(self) -> list[str]:
        """Shapes with both a mesh and a ``.vts`` file, by name."""
        return sorted(p.stem for p in (self.root / self.mesh_dir).glob("*.off") if self.vts(p.stem).is_file())

    def pair_specs(self) -> list[PairSpec]:
        if self._specs is None:
            path = self.root / self.pairs_file
            pairs = read_pair_list(path) if self.pairs is None else resolve_pairs(self.pairs, self.shapes(), str(self.root))
            if self.within_class:
                across = [p for p in pairs if shape_class(p.source) != shape_class(p.target)]
                if across:
                    raise DatasetError(
                        f"{path}: {len(across)} pairs cross classes (e.g. {across[0].source} {across[0].target}), "
                        "but this collection's .vts files are valid within a class only"
                    )
            if self.classes is not None:
                known = {shape_class(p.source) for p in pairs} | {shape_class(p.target) for p in pairs}
                unknown = sorted(set(self.classes) - known)
                if unknown:
                    raise DatasetError(f"{path}: no pairs of classes {unknown}; classes are {sorted(known)}")
                pairs = [p for p in pairs if shape_class(p.source) in self.classes and shape_class(p.target) in self.classes]
            self._specs = pairs
        return self._specs

    def shape_path(self, shape: str) -> Path:
        return self.root / self.mesh_dir / f"{shape}.off"

    def vts(self, shape: str, symmetric: bool = False) -> Path:
        return self.root / self.corres_dir / f"{shape}{'.sym' if symmetric else ''}.vts"

    def _points(self, shape: str, n: int, symmetric: bool = False):
        path = self.vts(shape, symmetric)
        return check_range(self.indices(path, base=1, columns=1), n, path, f"{shape} mesh", base=1), path

    def annotations(self, pair: PairSpec, n_source: int, n_target: int) -> Annotations:
        source_points, source_file = self._points(pair.source, n_source)
        target_points, target_file = self._points(pair.target, n_target)
        gt = corresponding_points(source_points, source_file, target_points, target_file, "lines",
                                  "line k of both must be the same template point")
        sym = None
        if self.symmetric:
            sym_points, sym_file = self._points(pair.target, n_target, symmetric=True)
            if sym_points.size != source_points.size:
                raise GroundTruthError(f"{sym_file} has {sym_points.size} lines but {source_file} has {source_points.size}")
            sym = GroundTruth(source_points, sym_points, f"{source_file.name} -> {sym_file.name}")
        initial = self.published_map(pair, n_source, n_target) if self.maps is not None else None
        landmarks = None
        if self.landmark_lines is not None:
            bad = self.landmark_lines[(self.landmark_lines < 0) | (self.landmark_lines >= source_points.size)]
            if bad.size:
                raise DatasetError(f"dataset.landmarks: line {int(bad[0])} is out of range [0, {source_points.size}) "
                                   f"of {source_file.name}")
            landmarks = np.stack([source_points[self.landmark_lines], target_points[self.landmark_lines]], 1)
        return Annotations(gt, sym, landmarks=landmarks, initial_map=initial)

    def map_path(self, pair: PairSpec) -> Path:
        return self.root / self.mesh_dir / "maps" / str(self.maps) / f"{pair.source}_{pair.target}.map"

    def published_map(self, pair: PairSpec, n_source: int, n_target: int) -> np.ndarray:
        """The pair's published vertex map (0-based), checked against both meshes."""
        path = require_file(self.map_path(pair), f"published map {self.maps!r} of pair {pair.name!r}")
        base = self.maps_index_base if self.maps_index_base is not None else (0 if str(self.maps).upper().startswith("BIM") else 1)
        entries = read_table(path)
        missing = int(np.isnan(entries).any(axis=1).sum())
        if missing:
            raise DatasetError(f"{path}: {missing} of {len(entries)} entries are NaN (vertices the map leaves "
                               "unmatched); a vertex map needs every vertex")
        values = check_range(self.indices(path, base=base, columns=1), n_target, path, f"{pair.target} mesh", base)
        if values.size != n_source:
            raise DatasetError(f"{path}: {values.size} lines, but {pair.source} has {n_source} vertices (one line per vertex)")
        return values
