"""SHREC'07 watertight models in the layout of the Kim et al. 2011 correspondence benchmark.

Layout: ``Meshes/<id>.off``; sparse ground truth ``Corrs/<id>.vts`` with rows ``vertex_id x y z``
(0-based vertex id; row k is feature k of the shape's class); shapes come in classes of 20 (ids
1-20 are class 1, human; 21-40 class 2, cup; and so on); feature names in ``Corrs/c<class>.info``
(lines ``k: name``); groups of symmetric features in ``Corrs/<class>.sym.info`` (one group of
feature numbers per line). A shape is part of the dataset when both its mesh and its ``.vts`` exist.

Pairs are formed within each class (``pairs="all"``: unordered, ``"ordered"``: both directions);
``classes`` selects class numbers. The symmetric ground truth, where a class has a ``.sym.info``,
maps each group of features onto itself in reverse order.

``landmarks`` (optional): feature numbers per class, ``{class: [k, ...]}``; a pair of that class then
carries those features as its landmarks (rows: source vertex, target vertex), and the features not
among them as a second ground truth ``held_out`` (column ``mean_error@held_out``), so that a method
initialized from the landmarks is also scored on points it was not given.

The shared data's ``shrec07_plane_bird`` holds the Plane (4) and Bird (13) classes in this layout as
they are (checked: the coordinates in each ``.vts`` row are those of its 0-based vertex).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from elastic_bench.datasets.base import (
    Annotations,
    DatasetError,
    FileDataset,
    PairSpec,
    check_range,
    corresponding_points,
    read_groups,
    require_file,
    resolve_pairs,
    symmetry_permutation,
)
from elastic_bench.core.ground_truth import GroundTruth

CLASS_SIZE = 20
# The benchmark's own README.txt: class numbers and names.
CLASS_NAMES = {
    1: "human", 2: "cup", 3: "glasses", 4: "plane", 5: "ant", 6: "chair", 7: "octopus", 8: "table",
    9: "teddy", 10: "hand", 11: "plier", 12: "fish", 13: "bird", 14: "spring", 15: "armadillo",
    16: "bust", 17: "mech", 18: "bearing", 19: "vase", 20: "fourleg",
}


def shape_class(shape_id: int) -> int:
    """Class number of a model id (1-20 -> 1, 21-40 -> 2, ...)."""
    return (int(shape_id) - 1) // CLASS_SIZE + 1


def class_name(class_number: int) -> str:
    return CLASS_NAMES.get(int(class_number), f"class {int(class_number)}")


class SHREC07Dataset(FileDataset):
    def __init__(self, root, classes: Sequence[int] | None = None, pairs: str = "all", name: str | None = None,
                 landmarks: Mapping | None = None):
        super().__init__(root, name)
        self.landmark_features = {int(c): [int(k) for k in ks] for c, ks in (landmarks or {}).items()}
        for c, ks in self.landmark_features.items():
            if not ks or len(set(ks)) != len(ks) or min(ks) < 0:
                raise DatasetError(f"{self.root}: landmarks of class {c} must be distinct feature numbers >= 0, got {ks}")
        for sub in ("Meshes", "Corrs"):
            if not (self.root / sub).is_dir():
                raise DatasetError(f"{self.root / sub}: missing (SHREC'07 layout needs Meshes/ and Corrs/)")
        ids = sorted(int(p.stem) for p in (self.root / "Meshes").glob("*.off") if p.stem.isdigit()
                     and (self.root / "Corrs" / f"{p.stem}.vts").is_file())
        by_class: dict[int, list[str]] = {}
        for i in ids:
            by_class.setdefault(shape_class(i), []).append(str(i))
        if classes is not None:
            unknown = sorted(set(int(c) for c in classes) - by_class.keys())
            if unknown:
                raise DatasetError(f"{self.root}: no shapes of classes {unknown}; classes present: {sorted(by_class)}")
            by_class = {c: by_class[c] for c in sorted(int(c) for c in classes)}
        if not by_class:
            raise DatasetError(f"{self.root}: no shape has both Meshes/<id>.off and Corrs/<id>.vts")
        self._specs = [p for members in by_class.values() for p in resolve_pairs(pairs, members, str(self.root))]

    def pair_specs(self) -> list[PairSpec]:
        return self._specs

    def shape_path(self, shape: str) -> Path:
        return self.root / "Meshes" / f"{shape}.off"

    def pair_group(self, name: str) -> str:
        """The class of a pair, by name (e.g. ``plane``): figures report each class on its own."""
        return class_name(shape_class(int(self.spec(name).source)))

    def feature_names(self, class_number: int) -> dict[int, str]:
        path = require_file(self.root / "Corrs" / f"c{class_number}.info", "feature names")
        names = {}
        for line in path.read_text().splitlines():
            if ":" in line:
                k, name = line.split(":", 1)
                names[int(k)] = name.strip()
        return names

    def _features(self, shape: str, n: int):
        path = self.root / "Corrs" / f"{shape}.vts"
        return check_range(self.indices(path, base=0, column=0, columns=4), n, path, f"mesh {shape}", base=0), path

    def annotations(self, pair: PairSpec, n_source: int, n_target: int) -> Annotations:
        source, source_file = self._features(pair.source, n_source)
        target, target_file = self._features(pair.target, n_target)
        gt = corresponding_points(source, source_file, target, target_file, "features",
                                  "both shapes of a class must list the class's features in the same order")
        sym_file = self.root / "Corrs" / f"{shape_class(int(pair.source))}.sym.info"
        sym = None
        if sym_file.is_file():
            perm = symmetry_permutation(read_groups(sym_file), target.size, sym_file)
            sym = GroundTruth(source, target[perm], f"{gt.name} (symmetric, {sym_file.name})")
        chosen = self.landmark_features.get(shape_class(int(pair.source)))
        if chosen is None:
            return Annotations(gt, sym)
        if max(chosen) >= source.size:
            raise DatasetError(f"{source_file}: landmark feature {max(chosen)} asked for, but the class has "
                               f"{source.size} features (0 to {source.size - 1})")
        rest = np.setdiff1d(np.arange(source.size), chosen)
        extra = {"held_out": GroundTruth(source[rest], target[rest], f"{gt.name} (features {rest.tolist()})")} if rest.size else {}
        return Annotations(gt, sym, landmarks=np.stack([source[chosen], target[chosen]], axis=1), extra_ground_truths=extra)
