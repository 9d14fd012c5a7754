"""Content-addressed on-disk cache of bases: key = hash(mesh arrays, builder parameters, version)."""

from __future__ import annotations

import hashlib
import json
import os
import warnings
from pathlib import Path

import numpy as np

from elastic_bench import __version__
from elastic_bench.core.basis import Basis
from elastic_bench.core.io import mesh_digest, write_atomically
from elastic_bench.core.mesh import Mesh
from elastic_bench.core.paths import cache_root
from elastic_bench.core.sparse_factor import DEFAULT as DEFAULT_FACTOR, default_backend

_ARRAYS = ("functions", "mass", "eigenvalues")


def _payload_digest(arrays: dict) -> str:
    h = hashlib.sha256()
    for name in _ARRAYS:
        h.update(np.ascontiguousarray(arrays[name]).tobytes())
    return h.hexdigest()


class BasisCache:
    """Bases stored as ``<root>/<key>.npz`` with a checksum; a corrupt entry is recomputed.

    ``root=None`` uses ``$ELASTIC_BENCH_CACHE/bases``; ``enabled=False`` always recomputes.
    """

    def __init__(self, root: str | os.PathLike | None = None, enabled: bool = True):
        self.root = Path(root) if root is not None else cache_root() / "bases"
        self.enabled = enabled

    def key(self, builder, mesh: Mesh) -> str:
        spec = {"params": builder.params(), "version": __version__}
        if (factor := default_backend()) != DEFAULT_FACTOR:  # bases of another factorization differ by round-off
            spec["factor"] = factor
        spec = json.dumps(spec, sort_keys=True, default=str)
        return hashlib.sha256(f"{mesh_digest(mesh)}|{spec}".encode()).hexdigest()[:32]

    def subfolder(self, name: str) -> Path | None:
        """Where other per-mesh results (e.g. the judge's self-check) are kept; None when caching is off."""
        return self.root / name if self.enabled else None

    def path(self, builder, mesh: Mesh) -> Path:
        return self.root / f"{self.key(builder, mesh)}.npz"

    def get(self, builder, mesh: Mesh) -> Basis:
        """The builder's basis of ``mesh``: read from the cache, or computed and stored. A composite
        builder (one with ``parts`` and ``combine``, e.g. the hybrid basis) is its parts' cached bases joined."""
        if getattr(builder, "parts", None):
            return builder.combine(*(self.get(part, mesh) for part in builder.parts))
        if not self.enabled:
            return builder.compute(mesh)
        path = self.path(builder, mesh)
        if path.exists():
            basis = self._read(path)
            if basis is not None:
                return basis
        basis = builder.compute(mesh)
        try:
            self._write(path, basis)
        except OSError as exc:  # a read-only or full cache costs the next run time, not this run's result
            warnings.warn(f"basis cache {self.root} is not writable ({type(exc).__name__}: {exc}); going on "
                          "without storing the basis (set cache.dir or $ELASTIC_BENCH_CACHE)", stacklevel=2)
        return basis

    def _read(self, path: Path) -> Basis | None:
        try:
            with np.load(path, allow_pickle=False) as data:
                arrays = {name: data[name] for name in _ARRAYS}
                meta = json.loads(str(data["meta"]))
            if meta["checksum"] != _payload_digest(arrays):
                raise ValueError("checksum mismatch")
            return Basis(arrays["functions"], arrays["mass"], arrays["eigenvalues"], meta["kind"], meta["params"])
        except Exception as exc:  # any unreadable entry is recomputed, never trusted
            warnings.warn(f"basis cache entry {path} is corrupt ({exc}); recomputing", stacklevel=3)
            path.unlink(missing_ok=True)
            return None

    def _write(self, path: Path, basis: Basis) -> None:
        arrays = {name: getattr(basis, name) for name in _ARRAYS}
        meta = {"kind": basis.kind, "params": basis.params, "checksum": _payload_digest(arrays)}
        write_atomically(path, lambda fh: np.savez(fh, meta=json.dumps(meta, default=str), **arrays))
