"""What produced a result (``provenance.json`` in every run folder and every publication): the exact
command, the code (git commit and whether the tree was dirty, package version), the software it ran on
(numpy, scipy, hydra-core, pyfmaps, potpourri3d, libigl; the BLAS and its threads; the sparse
factorization back-end), the machine (CPU model, core count), when it started and ended, its wall and
CPU seconds, and the pairs it covered. Older run folders hold the same core as ``run_info.json``."""

from __future__ import annotations

import json
import os
import platform
import resource
import subprocess
import sys
import time
from importlib import metadata
from pathlib import Path

from elastic_bench.core.io import write_atomically

PROVENANCE = "provenance.json"
LEGACY = "run_info.json"  # what run folders recorded before provenance.json
PACKAGES = ("numpy", "scipy", "hydra-core", "pyfmaps", "potpourri3d", "libigl", "scikit-sparse", "pandas")


def package_version(name: str = "elastic_bench") -> str | None:
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return None


def git_state(where: Path | None = None) -> dict:
    """``{"commit": sha or None, "dirty": bool or None}`` of the checkout the package runs from."""
    here = str(where or Path(__file__).resolve().parent)
    try:
        commit = subprocess.run(["git", "-C", here, "rev-parse", "HEAD"], capture_output=True, text=True, timeout=10)
        if commit.returncode != 0:
            return {"commit": None, "dirty": None}
        dirty = subprocess.run(["git", "-C", here, "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return {"commit": commit.stdout.strip(), "dirty": bool(dirty)}
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "dirty": None}


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def blas() -> list[dict]:
    """The BLAS libraries numpy and scipy load, with their thread counts (threadpoolctl)."""
    from threadpoolctl import threadpool_info

    return [{key: lib.get(key) for key in ("internal_api", "version", "num_threads", "architecture")}
            for lib in threadpool_info() if lib.get("user_api") == "blas"]


def cpu_seconds() -> float:
    """CPU seconds of this process and its finished children (user + system)."""
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def _when(seconds: float) -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(seconds))


def provenance(started: float, cpu_started: float, command: str | None = None, pairs=None,
               factorization: str | None = None) -> dict:
    """The record of an invocation that began at ``started`` (``time.time()``) with ``cpu_started``
    (:func:`cpu_seconds`) spent; ``command`` defaults to this process' command line."""
    ended = time.time()
    git = git_state()
    return {
        "command": command or " ".join([Path(sys.argv[0]).name or "python", *sys.argv[1:]]),
        "version": package_version(),
        "git_commit": git["commit"],
        "git_dirty": git["dirty"],
        "python": platform.python_version(),
        "packages": {name: package_version(name) for name in PACKAGES},
        "blas": blas(),
        "factorization": factorization,
        "cpu_model": cpu_model(),
        "cpu_count": os.cpu_count(),
        "started": _when(started),
        "ended": _when(ended),
        "wall_seconds": round(ended - started, 1),
        "cpu_seconds": round(cpu_seconds() - cpu_started, 1),
        "pairs": sorted(pairs) if pairs is not None else None,
    }


def write_provenance(out_dir: Path, record: dict) -> dict:
    write_atomically(Path(out_dir) / PROVENANCE, lambda fh: fh.write(json.dumps(record, indent=1).encode()))
    return record


def read_provenance(folder: Path) -> dict:
    """A folder's provenance (``provenance.json``, else an older ``run_info.json``); {} when it has none."""
    for name in (PROVENANCE, LEGACY):
        path = Path(folder) / name
        try:
            if path.is_file():
                return json.loads(path.read_text())
        except (OSError, ValueError):
            return {}
    return {}
