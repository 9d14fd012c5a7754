"""Per-pair results of a run directory, written atomically; a rerun skips what is already done.

Layout: ``<run>/pairs/<method>/<pair>.npz`` holds the vertex map, per-point errors and a JSON row
(the tidy per-pair record). The row carries a digest of the configuration that produced it and one of
the pair's input files (meshes, ground-truth and map files), so a changed configuration or a file changed
in place never reuses a stale result. An unreadable stored file counts as missing (a warning names it)."""

from __future__ import annotations

import hashlib
import json
import re
import warnings
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from elastic_bench.core.io import write_atomically

_SAFE = re.compile(r"[^A-Za-z0-9._=+-]+")


def config_digest(*parts) -> str:
    """Short stable hash of JSON-serializable configuration parts. A ``_target_`` enters by the name it
    instantiates, not its module path, so moving a class between modules keeps every stored result."""
    return hashlib.sha256(json.dumps(_by_target_name(parts), sort_keys=True, default=str).encode()).hexdigest()[:16]


def _by_target_name(value):
    """``value`` with every ``_target_: pkg.module.Name`` replaced by ``Name``."""
    if isinstance(value, dict):
        return {key: item.rsplit(".", 1)[-1] if key == "_target_" and isinstance(item, str) else _by_target_name(item)
                for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [_by_target_name(item) for item in value]
    return value


def safe_name(name: str) -> str:
    """A file-name-safe version of a pair or method label."""
    return _SAFE.sub("_", name).strip("_") or "_"


class FileDigests:
    """Content digests of input files, each file hashed once per (size, mtime) it is seen with."""

    def __init__(self):
        self._seen: dict[tuple, str] = {}

    def file(self, path: Path) -> str:
        stat = path.stat()
        key = (str(path), stat.st_size, stat.st_mtime_ns)
        if key not in self._seen:
            h = hashlib.blake2b(digest_size=16)
            with open(path, "rb") as fh:
                for block in iter(lambda: fh.read(1 << 20), b""):
                    h.update(block)
            self._seen[key] = h.hexdigest()
        return self._seen[key]

    def files(self, paths: Iterable[Path]) -> str:
        """One digest of several files (their names and contents), order-independent."""
        return config_digest(sorted((Path(p).name, self.file(Path(p))) for p in paths))


class RunStore:
    """``inputs`` (pair -> digest of its input files) is stamped on every saved row and must match for a
    stored result to count as done; pairs not in it (or ``inputs=None``) are judged by the configuration alone."""

    def __init__(self, root: str | Path, inputs: dict[str, str] | None = None):
        self.root = Path(root)
        self.inputs = inputs or {}

    def path(self, method: str, pair: str) -> Path:
        return self.root / "pairs" / safe_name(method) / f"{safe_name(pair)}.npz"

    def _current(self, row: dict, digest: str | None) -> bool:
        """Whether a stored row comes from this configuration (``digest``) and the pair's present input files."""
        fresh_inputs = row.get("pair") not in self.inputs or row.get("input_digest") == self.inputs[row["pair"]]
        return (digest is None or row.get("digest") == digest) and fresh_inputs

    def is_done(self, method: str, pair: str, digest: str) -> bool:
        row = self.read_row(self.path(method, pair))
        return row is not None and self._current(row, digest)

    def save(self, method: str, pair: str, row: dict, arrays: dict[str, np.ndarray]) -> Path:
        path = self.path(method, pair)
        if pair in self.inputs:
            row = {**row, "input_digest": self.inputs[pair]}
        payload = {"row": json.dumps(row, default=_to_builtin), **arrays}
        write_atomically(path, lambda fh: np.savez_compressed(fh, **payload))
        return path

    def load(self, method: str, pair: str) -> dict[str, np.ndarray]:
        with np.load(self.path(method, pair), allow_pickle=False) as data:
            return {k: data[k] for k in data.files if k != "row"}

    @staticmethod
    def read_row(path: Path) -> dict | None:
        """The stored row, or None when the file is missing or unreadable (then it is recomputed). Every
        array is read, so a truncated or corrupt file is caught here and not when the outputs are written."""
        if not path.is_file():
            return None
        try:
            with np.load(path, allow_pickle=False) as data:
                for name in data.files:
                    data[name]
                return json.loads(str(data["row"]))
        except Exception as exc:  # zipfile.BadZipFile, truncated members, bad JSON: never trusted
            warnings.warn(f"stored result {path} is unreadable ({type(exc).__name__}: {exc}); recomputing it",
                          stacklevel=2)
            return None

    def rows(self, digests: dict[str, str] | None = None, pairs: Iterable[str] | None = None) -> list[dict]:
        """All stored rows; with ``digests`` (method -> digest) only the current configuration's, and only
        those whose input files are unchanged; with ``pairs`` only those pairs' (a run's selection: a folder
        may hold more pairs from an earlier, larger selection)."""
        keep = None if pairs is None else set(pairs)
        rows = []
        for path in sorted(self.root.glob("pairs/*/*.npz")):
            row = self.read_row(path)
            if row is None or (keep is not None and row.get("pair") not in keep):
                continue
            if digests is not None and not (row.get("method") in digests and self._current(row, digests[row["method"]])):
                continue
            rows.append(row)
        return rows


def _to_builtin(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return str(value)
