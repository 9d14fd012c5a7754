"""Small file and content helpers shared across the package: digests of meshes, atomic writes.

Imports nothing of ours (the mesh type is for readers), so that caches, evaluation,
stores and figures can share them without depending on one another."""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from elastic_bench.core.mesh import Mesh


def mesh_digest(mesh: Mesh) -> str:
    """SHA-256 of the vertex and face arrays (dtype, shape and bytes)."""
    h = hashlib.sha256()
    for a in (mesh.vertices, mesh.faces):
        h.update(f"{a.dtype}{a.shape}".encode())
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def _umask_mode() -> int:
    """0o666 less the process umask: the mode ``open()`` would give a new file (mkstemp gives 0600)."""
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def write_atomically(path: Path, write) -> None:
    """Call ``write(file_object)`` on a temporary file beside ``path`` and rename it into place, with the
    permissions the umask gives new files."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            write(fh)
        os.chmod(tmp, _umask_mode())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
