"""Shared fixtures. Real-data tests read ../shared/data (or $ELASTIC_BENCH_DATA); in CI they never skip.
Every test that uses the ``shared_data`` fixture (directly or through another fixture) is marked ``realdata``;
``slow`` marks the tests of more than a few seconds: ``pytest -m "not slow"`` is the fast subset."""

import os

import numpy as np
import pytest

from elastic_bench.core.paths import data_root


@pytest.fixture(scope="session")
def shared_data():
    """Root of the real datasets; missing data fails under CI=true and skips elsewhere."""
    root = data_root()
    if not (root / "README.md").is_file():
        message = f"real data not found at {root} (set ELASTIC_BENCH_DATA)"
        if os.environ.get("CI"):
            pytest.fail(message)
        pytest.skip(message)
    return root


@pytest.fixture(autouse=True, scope="session")
def _isolated_cache(tmp_path_factory):
    """The whole session (module-scoped fixtures included) uses a private basis cache, never the user's."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("ELASTIC_BENCH_CACHE", str(tmp_path_factory.getbasetemp() / "cache"))
        yield


@pytest.fixture
def rng():
    return np.random.default_rng(0)


def pytest_collection_modifyitems(config, items):
    for item in items:
        if "shared_data" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.realdata)
