"""The dataset abstraction: named pairs of shapes with ground truth, optional symmetric ground truth,
landmarks and initial maps, and the file-reading helpers every loader shares.

A loader is a small class configured by constructor arguments (one Hydra ``_target_`` each). The
runner asks for :meth:`Dataset.pair_names` (cheap), :meth:`Dataset.validate` (every file of the
selected pairs exists and its indices fit the meshes, before any heavy work) and
:meth:`Dataset.load_pair` (meshes loaded, validated and scaled to unit area; cached per instance,
since one shape appears in many pairs).
"""

from __future__ import annotations

import re
from abc import ABC, abstractmethod
from collections import OrderedDict
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from elastic_bench.core.correspondence import PairInputs
from elastic_bench.core.ground_truth import CorrespondingSets, GroundTruth, GroundTruthError
from elastic_bench.core.mesh import MESH_SUFFIXES, Mesh, load_mesh, off_vertex_count
from elastic_bench.core.paths import DATA_ENV

PAIR_SEPARATOR = "__"


class DatasetError(ValueError):
    """A dataset that cannot be used as configured: missing root or file, unknown pair or shape."""


@dataclass(frozen=True)
class LoadedPair:
    """One pair, ready for a method: unit-area meshes and ground truth that fits them.

    ``landmarks``: (L, 2) rows (source vertex, target vertex). ``initial_map``: a source -> target
    vertex map shipped with the data. ``extra_ground_truths``: further ground truths of the pair
    (e.g. sparse feature points beside a dense map), by name. ``corresponding_sets``: vertex sets whose
    images belong on a target set (e.g. creases), by name.
    """

    name: str
    source: Mesh
    target: Mesh
    ground_truth: GroundTruth
    symmetric_ground_truth: GroundTruth | None = None
    landmarks: np.ndarray | None = None
    initial_map: np.ndarray | None = None
    extra_ground_truths: Mapping[str, GroundTruth] = field(default_factory=dict)
    corresponding_sets: Mapping[str, CorrespondingSets] = field(default_factory=dict)

    def facts(self) -> "PairFacts":
        return PairFacts(self.source.n_vertices, self.target.n_vertices, self.landmarks is not None,
                         self.initial_map is not None)

    def inputs(self) -> PairInputs:
        """What a method may see (the ground truth is there only for ablation initializers)."""
        return PairInputs(self.name, self.source, self.target, self.landmarks, self.initial_map, self.ground_truth)


@dataclass(frozen=True)
class PairFacts:
    """What the runner checks before any work (:meth:`Dataset.facts`): the meshes' vertex counts and which
    optional annotations (``landmarks``, ``initial_map``) the pair has."""

    n_source: int
    n_target: int
    landmarks: bool = False
    initial_map: bool = False


class Dataset(ABC):
    """Named pairs of shapes. Subclasses set ``name`` and implement the three methods below."""

    name: str

    @abstractmethod
    def pair_names(self) -> list[str]:
        """All pair names, without loading any mesh."""

    @abstractmethod
    def load_pair(self, name: str) -> LoadedPair:
        """The pair's meshes (validated, unit area) and annotations, validated against them."""

    @abstractmethod
    def validate(self, names: Sequence[str] | None = None) -> None:
        """Raise a clear error if a file of the selected pairs (default: all) is missing or its
        indices do not fit the meshes. Reads headers and index files only."""

    def facts(self, names: Sequence[str]) -> dict[str, PairFacts]:
        """:class:`PairFacts` of the named pairs. This default loads each pair; file datasets answer
        from what :meth:`validate` read (headers and index files)."""
        return {name: self.load_pair(name).facts() for name in names}

    def input_files(self, name: str) -> list[Path]:
        """The files a pair's results depend on (meshes, ground-truth and map files), for the digest that
        invalidates stored results when one changes; none for generated data (the configuration says all)."""
        return []

    def __len__(self) -> int:
        return len(self.pair_names())

    def __iter__(self) -> Iterator[LoadedPair]:
        return (self.load_pair(name) for name in self.pair_names())


# ------------------------------------------------------------------------------------ file datasets
@dataclass(frozen=True)
class PairSpec:
    """A pair by shape names; ``name`` is ``<source>__<target>``."""

    source: str
    target: str

    @property
    def name(self) -> str:
        return f"{self.source}{PAIR_SEPARATOR}{self.target}"


@dataclass
class Annotations:
    """What a loader reads for a pair besides the meshes (0-based, already checked against vertex counts)."""

    ground_truth: GroundTruth
    symmetric_ground_truth: GroundTruth | None = None
    landmarks: np.ndarray | None = None
    initial_map: np.ndarray | None = None
    extra_ground_truths: dict[str, GroundTruth] = field(default_factory=dict)


class FileDataset(Dataset):
    """A dataset of mesh files under ``root``. Subclasses give the pairs, each shape's file and the
    pair's annotations (read with the helpers below, which check indices against vertex counts)."""

    def __init__(self, root, name: str | None = None, mesh_cache_size: int = 64):
        self.root = require_root(root)
        self.name = name or self.root.name
        self._meshes: OrderedDict[str, Mesh] = OrderedDict()
        self._mesh_cache_size = mesh_cache_size
        self._files: dict[tuple, np.ndarray] = {}
        self._facts: dict[str, PairFacts] = {}
        self._inputs: dict[str, list[Path]] = {}
        self._reading: set[Path] | None = None

    # ---- to implement
    @abstractmethod
    def pair_specs(self) -> list[PairSpec]:
        """The pairs (cheap: may read a pair list, never a mesh)."""

    @abstractmethod
    def shape_path(self, shape: str) -> Path:
        """The mesh file of a shape."""

    @abstractmethod
    def annotations(self, pair: PairSpec, n_source: int, n_target: int) -> Annotations:
        """Ground truth and the rest for a pair whose meshes have these vertex counts."""

    # ---- the Dataset interface
    def pair_names(self) -> list[str]:
        return [p.name for p in self.pair_specs()]

    def spec(self, name: str) -> PairSpec:
        specs = {p.name: p for p in self.pair_specs()}
        if name not in specs:
            raise DatasetError(f"{self.name}: no pair {name!r}; pairs look like {list(specs)[:3]}")
        return specs[name]

    def load_pair(self, name: str) -> LoadedPair:
        pair = self.spec(name)
        source, target = self.mesh(pair.source), self.mesh(pair.target)
        ann = self._annotations(pair, source.n_vertices, target.n_vertices)
        for gt in (ann.ground_truth, ann.symmetric_ground_truth, *ann.extra_ground_truths.values()):
            if gt is not None:
                gt.validate(source, target)
        return LoadedPair(name, source, target, ann.ground_truth, ann.symmetric_ground_truth, ann.landmarks,
                          ann.initial_map, dict(ann.extra_ground_truths))

    def validate(self, names: Sequence[str] | None = None) -> None:
        specs = self.pair_specs() if names is None else [self.spec(n) for n in names]
        counts: dict[str, int] = {}
        for pair in specs:
            for shape in (pair.source, pair.target):
                if shape not in counts:
                    counts[shape] = vertex_count(self.shape_path(shape))
            ann = self._annotations(pair, counts[pair.source], counts[pair.target])
            self._facts[pair.name] = PairFacts(counts[pair.source], counts[pair.target], ann.landmarks is not None,
                                               ann.initial_map is not None)

    def facts(self, names: Sequence[str]) -> dict[str, PairFacts]:
        unknown = [n for n in names if n not in self._facts]
        if unknown:
            self.validate(unknown)
        return {n: self._facts[n] for n in names}

    def input_files(self, name: str) -> list[Path]:
        if name not in self._inputs:
            self.validate([name])
        return self._inputs[name]

    def _annotations(self, pair: PairSpec, n_source: int, n_target: int) -> Annotations:
        """:meth:`annotations`, recording the index files it reads (with the meshes: the pair's input files)."""
        self._reading = set()
        try:
            ann = self.annotations(pair, n_source, n_target)
            meshes = {self.shape_path(pair.source), self.shape_path(pair.target)}
            self._inputs[pair.name] = sorted(meshes | self._reading)
        finally:
            self._reading = None
        return ann

    def mesh(self, shape: str) -> Mesh:
        """A shape's mesh, loaded (validated, unit area) once per instance while it stays in the cache."""
        if shape not in self._meshes:
            self._meshes[shape] = load_mesh(require_file(self.shape_path(shape), f"mesh of shape {shape!r}"))
            while len(self._meshes) > self._mesh_cache_size:
                self._meshes.popitem(last=False)
        self._meshes.move_to_end(shape)
        return self._meshes[shape]

    # ---- reading with a per-instance cache (index files are shared by many pairs)
    def record_input(self, path: Path) -> None:
        """Count ``path`` among the input files of the pair whose annotations are being read (its digest
        then invalidates stored results when the file changes); :meth:`indices` does it for text files."""
        if self._reading is not None:
            self._reading.add(path)

    def indices(self, path: Path, base: int, column: int = 0, columns: int | None = None, row: bool = False) -> np.ndarray:
        self.record_input(path)
        key = (path, base, column, columns, row)
        if key not in self._files:
            self._files[key] = read_indices(path, base, column, columns, row)
        return self._files[key]


# ------------------------------------------------------------------------------------ helpers
def require_root(root) -> Path:
    """``root`` as a Path, or a clear error naming it and the data setting."""
    path = Path(str(root)).expanduser()
    if not path.is_dir():
        raise DatasetError(
            f"dataset root {path} does not exist: point the dataset's root at a local copy, or set "
            f"{DATA_ENV} to the folder that holds the datasets (see elastic_bench.datasets.download)"
        )
    return path


def require_file(path: Path, what: str) -> Path:
    if not path.is_file():
        raise DatasetError(f"{path}: missing ({what})")
    return path


def read_table(path: Path) -> np.ndarray:
    """A whitespace-separated text file of numbers as a 2-d float array ('#' comments)."""
    require_file(path, "index file")
    try:
        table = np.loadtxt(path, ndmin=2, comments="#")
    except ValueError as exc:
        raise GroundTruthError(f"{path}: not a table of numbers ({exc})") from exc
    if table.size == 0:
        raise GroundTruthError(f"{path}: empty")
    return table


def read_indices(path: Path, base: int, column: int = 0, columns: int | None = None, row: bool = False) -> np.ndarray:
    """0-based vertex ids from column ``column`` of a whitespace-separated text file written with
    index base ``base`` (integers, or floats with integral values such as ``7.529e+03``).
    ``columns``: the number of columns every row must have (None: any). ``row``: the file is a
    single line of ids instead."""
    table = read_table(path)
    if row:
        if table.shape[0] != 1:
            raise GroundTruthError(f"{path}: expected all ids on one line, found {table.shape[0]} lines")
        table = table.T
    if columns is not None and table.shape[1] != columns:
        raise GroundTruthError(f"{path}: expected {columns} columns per line, found {table.shape[1]}")
    if column >= table.shape[1]:
        raise GroundTruthError(f"{path}: has {table.shape[1]} columns, column {column} was asked for")
    return read_indices_array(table[:, column], base, str(path))


def read_indices_array(values: np.ndarray, base: int, where: str, entry: str = "line") -> np.ndarray:
    """0-based vertex ids from numbers written with index base ``base`` (integral floats accepted);
    a non-integral, non-finite or below-base entry is an error naming ``where`` and the entry."""
    values = np.asarray(values, dtype=float)
    bad = np.flatnonzero(~np.isfinite(values) | (values != np.round(values)))
    if bad.size:
        raise GroundTruthError(f"{where}: {entry} {bad[0] + 1} holds {values[bad[0]]!r}, not a vertex index")
    values = values.astype(np.int64) - base
    if values.min() < 0:
        number = int(np.argmin(values)) + 1
        hint = " (the file is read as 1-based but contains 0: is it 0-based?)" if base == 1 and values.min() == -1 else ""
        raise GroundTruthError(f"{where}: {entry} {number} holds index {values.min() + base}, below the index base {base}{hint}")
    return values


def check_range(values: np.ndarray, n: int, path, mesh_label: str, base: int) -> np.ndarray:
    """Raise if a vertex id (0-based) is >= n; hint at a wrong index base when it looks like one."""
    if values.max() >= n:
        hint = ""
        if base == 0 and values.max() == n and values.min() >= 1:
            hint = " (the largest index equals the vertex count and none is 0: is the file 1-based?)"
        raise GroundTruthError(
            f"{path}: index {values.max() + base} (base {base}) out of range for {mesh_label} with {n} vertices{hint}"
        )
    return values


def check_length(values: np.ndarray, n: int, path, mesh_label: str) -> np.ndarray:
    """Raise unless a dense per-vertex file has exactly one entry per vertex of the mesh."""
    if values.size != n:
        raise GroundTruthError(f"{path}: {values.size} lines, but {mesh_label} has {n} vertices (one line per vertex)")
    return values


def vertex_count(path: Path) -> int:
    """Number of vertices of a mesh file, from its header where the format has one (OFF, PLY)."""
    require_file(path, "mesh")
    suffix = path.suffix.lower()
    if suffix == ".off":
        count = off_vertex_count(path)
        if count is not None:
            return count
    elif suffix == ".obj":
        with open(path, "rb") as fh:
            return sum(1 for line in fh if line.startswith(b"v "))
    elif suffix == ".ply":
        with open(path, "rb") as fh:
            for line in fh:
                m = re.match(rb"element\s+vertex\s+(\d+)", line)
                if m:
                    return int(m.group(1))
                if line.strip() == b"end_header":
                    break
    return load_mesh(path, normalize=False, validate=False).n_vertices


def find_mesh(folder: Path, stem: str) -> Path:
    """The mesh file ``folder/stem.<suffix>`` for the first supported suffix that exists."""
    for suffix in MESH_SUFFIXES:
        path = folder / f"{stem}{suffix}"
        if path.is_file():
            return path
    raise DatasetError(f"{folder}: no mesh file for shape {stem!r} (looked for {', '.join(MESH_SUFFIXES)})")


def resolve_pairs(spec, shapes: Sequence[str], where: str) -> list[PairSpec]:
    """Pairs from a spec: ``"all"`` (every unordered pair, i < j), ``"ordered"`` (both directions),
    ``"reference"`` (the first shape to every other), or explicit ``[[source, target], ...]`` /
    ``["source target", ...]``."""
    shapes = list(shapes)
    if isinstance(spec, str):
        if spec == "all":
            return [PairSpec(a, b) for i, a in enumerate(shapes) for b in shapes[i + 1 :]]
        if spec == "ordered":
            return [PairSpec(a, b) for a in shapes for b in shapes if a != b]
        if spec == "reference":
            return [PairSpec(shapes[0], b) for b in shapes[1:]]
        raise DatasetError(f"{where}: pairs must be 'all', 'ordered', 'reference' or a list of pairs, got {spec!r}")
    out = []
    known = set(shapes)
    for item in spec:
        parts = item.split() if isinstance(item, str) else list(item)
        if len(parts) != 2:
            raise DatasetError(f"{where}: a pair is two shape names, got {item!r}")
        unknown = [s for s in parts if s not in known]
        if unknown:
            raise DatasetError(f"{where}: unknown shapes {unknown} in pair {item!r}; known e.g. {shapes[:4]}")
        out.append(PairSpec(str(parts[0]), str(parts[1])))
    return out


def read_pair_list(path: Path) -> list[PairSpec]:
    """A pair list file: one ``source target`` per line (tabs or spaces; '#' comments)."""
    require_file(path, "pair list")
    pairs = []
    for number, line in enumerate(path.read_text().splitlines(), 1):
        parts = line.split("#", 1)[0].split()
        if not parts:
            continue
        if len(parts) != 2:
            raise DatasetError(f"{path}: line {number} should hold two shape names, got {line!r}")
        pairs.append(PairSpec(parts[0], parts[1]))
    if not pairs:
        raise DatasetError(f"{path}: no pairs")
    return pairs


FEATURE_NAME_LINE = re.compile(r"^\s*\d+\s*:")  # ``0: one end``: a feature's name, not a group


def read_groups(path: Path) -> list[list[int]]:
    """Groups of feature numbers, one group per line (blank lines skipped). Lines that name a feature
    (``k: name``, as some classes of the Kim et al. benchmark list after their groups) are skipped too."""
    require_file(path, "symmetry groups")
    groups = []
    for number, line in enumerate(path.read_text().splitlines(), 1):
        parts = line.split()
        if parts and not FEATURE_NAME_LINE.match(line):
            try:
                groups.append([int(p) for p in parts])
            except ValueError as exc:
                raise DatasetError(f"{path}: line {number} is not a list of feature numbers: {line!r}") from exc
    return groups


def symmetry_permutation(groups: Sequence[Sequence[int]], n_features: int, path) -> np.ndarray:
    """Feature k's symmetric counterpart: each group maps onto itself in reverse order (a swap for
    left/right pairs, identity for features on the symmetry plane)."""
    perm = np.arange(n_features)
    seen = set()
    for group in groups:
        if any(k < 0 or k >= n_features for k in group) or seen & set(group):
            raise GroundTruthError(f"{path}: group {list(group)} names a feature outside [0, {n_features}) or twice")
        seen |= set(group)
        perm[list(group)] = list(group)[::-1]
    return perm


def corresponding_points(source, source_file: Path, target, target_file: Path, what: str, hint: str) -> GroundTruth:
    """Ground truth from two index files whose k-th entries correspond (``.vts`` lines, feature rows);
    their lengths must agree, else a clear error with ``hint`` saying why they should."""
    if source.size != target.size:
        raise GroundTruthError(f"{source_file} has {source.size} {what} but {target_file} has {target.size}: {hint}")
    return GroundTruth(source, target, f"{source_file.name} -> {target_file.name}")


def identity_ground_truth(n_source: int, n_target: int, where: str) -> GroundTruth:
    """Dense identity (meshes that share vertex ids); both meshes must have the same vertex count."""
    if n_source != n_target:
        raise GroundTruthError(f"{where}: identity ground truth needs equal vertex counts, got {n_source} and {n_target}")
    return GroundTruth.dense(np.arange(n_source), "identity (shared vertex ids)")
