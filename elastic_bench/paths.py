"""Where real data and caches live: one setting each, overridable by environment variables."""

import os
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
DATA_ENV = "ELASTIC_BENCH_DATA"
CACHE_ENV = "ELASTIC_BENCH_CACHE"


def _setting(name: str, default: Path) -> Path:
    """The path in environment variable ``name``; unset or empty (``NAME=``) means ``default``, never the cwd."""
    return Path(os.environ.get(name) or default).expanduser().resolve()


def data_root() -> Path:
    """Root of the real datasets: $ELASTIC_BENCH_DATA, else ``../shared/data`` beside the checkout."""
    return _setting(DATA_ENV, REPO_ROOT.parent / "shared" / "data")


def cache_root() -> Path:
    """Root of on-disk caches (bases, geodesics): $ELASTIC_BENCH_CACHE, else ``~/.cache/elastic_bench``."""
    return _setting(CACHE_ENV, Path.home() / ".cache" / "elastic_bench")
