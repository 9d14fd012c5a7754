"""Where configs, real data and caches live: one setting each, overridable by environment variables.

The Hydra configs (``conf/``, with ``conf/experiments`` -> ``experiments/``) are the package
``elastic_bench._conf``: ``pyproject.toml`` maps it onto the top-level ``conf/`` folder, so an
editable install reads the checkout's files and a wheel carries its own copy. Both are found through
:mod:`importlib.resources`; only a source tree imported without an install of itself (a checkout's tests
beside a wheel install) reads ``conf/`` directly."""

import os
from importlib import resources
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[2]  # the checkout, when the package runs from one
DATA_ENV = "ELASTIC_BENCH_DATA"
CACHE_ENV = "ELASTIC_BENCH_CACHE"


def conf_dir() -> Path:
    """The primary Hydra config folder (``conf/`` of the checkout, or the wheel's copy). The source tree
    itself has no ``elastic_bench._conf``: imported from a checkout while a wheel is installed (pytest run
    in the checkout), the package reads the checkout's ``conf/``."""
    try:
        return Path(str(resources.files("elastic_bench._conf")))
    except ModuleNotFoundError:
        if in_checkout():
            return REPO_ROOT / "conf"
        raise


def experiments_dir() -> Path:
    """One config per paper figure (``experiments/``, the ``experiments`` group of :func:`conf_dir`)."""
    return conf_dir() / "experiments"


def in_checkout() -> bool:
    """Whether the package runs from a source checkout (editable install), not from an installed wheel."""
    return (REPO_ROOT / "pyproject.toml").is_file() and (REPO_ROOT / "conf" / "config.yaml").is_file()


def project_root() -> Path:
    """Where outputs, published figures (``results/``) and regression baselines live: the checkout,
    or, for a wheel install, the current directory."""
    return REPO_ROOT if in_checkout() else Path.cwd()


def _setting(name: str, default: Path) -> Path:
    """The path in environment variable ``name``; unset or empty (``NAME=``) means ``default``, never the cwd."""
    return Path(os.environ.get(name) or default).expanduser().resolve()


def data_root() -> Path:
    """Root of the real datasets: $ELASTIC_BENCH_DATA, else ``../shared/data`` beside the checkout
    (beside the current directory for a wheel install)."""
    return _setting(DATA_ENV, project_root().parent / "shared" / "data")


def cache_root() -> Path:
    """Root of on-disk caches (bases, geodesics): $ELASTIC_BENCH_CACHE, else ``~/.cache/elastic_bench``."""
    return _setting(CACHE_ENV, Path.home() / ".cache" / "elastic_bench")
