"""Content-addressed basis cache: hits, key sensitivity, corruption recovery."""

import numpy as np
import pytest

from elastic_bench.bases.cache import BasisCache
from elastic_bench.bases.laplace import LaplaceBeltramiBasis
from elastic_bench.core.mesh import Mesh
from tests.meshes import icosphere


class CountingBuilder(LaplaceBeltramiBasis):
    calls = 0

    def compute(self, mesh):
        CountingBuilder.calls += 1
        return super().compute(mesh)


@pytest.fixture
def sphere():
    return icosphere(2).normalized()


def test_second_request_is_a_file_read(tmp_path, sphere):
    cache, builder = BasisCache(tmp_path), CountingBuilder(k=8)
    CountingBuilder.calls = 0
    first = cache.get(builder, sphere)
    second = cache.get(builder, sphere)
    assert CountingBuilder.calls == 1 and len(list(tmp_path.glob("*.npz"))) == 1
    np.testing.assert_array_equal(first.functions, second.functions)
    assert second.params == first.params and second.kind == "lb"
    assert not list(tmp_path.glob(".*.tmp"))


def test_key_depends_on_mesh_and_parameters(tmp_path, sphere):
    cache = BasisCache(tmp_path)
    moved = Mesh(sphere.vertices * 1.0000001, sphere.faces)
    keys = {cache.key(LaplaceBeltramiBasis(k=8), sphere), cache.key(LaplaceBeltramiBasis(k=9), sphere),
            cache.key(LaplaceBeltramiBasis(k=8, drop_constant=True), sphere), cache.key(LaplaceBeltramiBasis(k=8), moved)}
    assert len(keys) == 4
    assert cache.key(LaplaceBeltramiBasis(k=8), sphere) == BasisCache(tmp_path / "other").key(LaplaceBeltramiBasis(k=8), sphere)


@pytest.mark.parametrize("damage", ["truncate", "flip"])
def test_corrupt_entry_is_detected_and_recomputed(tmp_path, sphere, damage):
    cache, builder = BasisCache(tmp_path), CountingBuilder(k=8)
    reference = cache.get(builder, sphere)
    path = cache.path(builder, sphere)
    data = bytearray(path.read_bytes())
    if damage == "truncate":
        data = data[: len(data) // 2]
    else:  # flip bytes in the middle of the stored functions
        data[len(data) // 2 : len(data) // 2 + 8] = bytes(8)
    path.write_bytes(bytes(data))
    CountingBuilder.calls = 0
    with pytest.warns(UserWarning, match="corrupt"):
        recovered = cache.get(builder, sphere)
    assert CountingBuilder.calls == 1
    np.testing.assert_array_equal(recovered.functions, reference.functions)


def test_disabled_cache_writes_nothing(tmp_path, sphere):
    BasisCache(tmp_path, enabled=False).get(LaplaceBeltramiBasis(k=4), sphere)
    assert not list(tmp_path.iterdir())


def test_unwritable_cache_warns_and_goes_on(tmp_path, sphere):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")  # a cache root below a file cannot be created, even by root
    cache = BasisCache(blocker / "bases")
    with pytest.warns(UserWarning, match=f"basis cache {blocker / 'bases'} is not writable"):
        basis = cache.get(LaplaceBeltramiBasis(k=6), sphere)
    assert basis.k == 6


def test_cache_files_respect_the_umask(tmp_path, sphere):
    import os
    import stat

    old = os.umask(0o022)
    try:
        cache = BasisCache(tmp_path)
        cache.get(LaplaceBeltramiBasis(k=6), sphere)
    finally:
        os.umask(old)
    (path,) = tmp_path.glob("*.npz")
    assert stat.S_IMODE(path.stat().st_mode) == 0o644
