"""A start read from a vertex-map file, or the pair's own published initial map."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from elastic_bench.core.basis import Basis
from elastic_bench.core.correspondence import Correspondence, PairInputs
from elastic_bench.core.validation import vertex_map
from elastic_bench.methods.init.common import InitializerError


@dataclass(frozen=True)
class FileMapInit:
    """A source -> target vertex map read from a text file (one target index per source vertex; floats
    such as ``1.0e+02`` are accepted when integral), or the pair's own ``initial_map`` when ``path`` is None.
    ``index_base`` is subtracted (1 for 1-based files)."""

    path: str | None = None
    index_base: int = 0

    def __post_init__(self):
        if self.path is not None and not Path(self.path).is_file():
            raise FileNotFoundError(f"FileMapInit: map file not found: {self.path}")

    @property
    def needs(self) -> tuple[str, ...]:
        return ("initial_map",) if self.path is None else ()

    def __call__(self, pair: PairInputs, basis1: Basis | None = None, basis2: Basis | None = None) -> Correspondence:
        t0 = time.perf_counter()
        if self.path is None:
            if pair.initial_map is None:
                raise InitializerError(f"FileMapInit: no path given and pair {pair.name!r} has no initial map")
            raw, name = np.asarray(pair.initial_map), f"initial map of pair {pair.name!r}"
        else:
            path = Path(self.path)
            try:
                raw = np.loadtxt(path, ndmin=1)
            except ValueError as exc:
                raise InitializerError(f"FileMapInit: {path} is not a column of vertex indices ({exc})") from exc
            if raw.ndim == 2 and raw.shape[1] == 1:
                raw = raw[:, 0]
            name = str(path)
        p2p = vertex_map(raw - self.index_base, pair.target.n_vertices, pair.source.n_vertices, name, integral_floats=True)
        return Correspondence(p2p, history=[{"step": "file_map", "seconds": time.perf_counter() - t0, "final": True}])


