import numpy as np
import pytest

from elastic_bench.evaluation.geodesics import (
    DijkstraGeodesics,
    ExactGeodesics,
    FastMarchingGeodesics,
    GeodesicCache,
    GeodesicError,
    HeatGeodesics,
    pair_distances,
)
from elastic_bench.core.mesh import Mesh, load_mesh
from tests.meshes import icosphere


class CountingBackend:
    """Wraps a backend and records how many rows it was asked for."""

    def __init__(self, inner):
        self.inner, self.name, self.calls = inner, inner.name, 0

    def distances(self, mesh, sources):
        self.calls += len(sources)
        return self.inner.distances(mesh, sources)


@pytest.fixture(scope="module")
def faust_mesh(shared_data):
    return load_mesh(shared_data / "faust_5k" / "vtx_5k" / "tr_reg_000.off")


def test_exact_matches_great_circle_on_sphere():
    sphere = icosphere(4)
    unit = sphere.vertices / np.linalg.norm(sphere.vertices, axis=1, keepdims=True)
    sources = np.array([0, 100, 2000])
    exact = ExactGeodesics().distances(sphere, sources)
    great_circle = np.arccos(np.clip(unit[sources] @ unit.T, -1, 1))
    assert np.all(exact[np.arange(3), sources] == 0)
    far = great_circle > 0.2
    rel = np.abs(exact[far] - great_circle[far]) / great_circle[far]
    print(f"exact vs great circle on icosphere(4): max rel {rel.max():.4f}")
    assert rel.max() < 0.01


def test_backends_against_exact_on_real_mesh(faust_mesh):
    sources = np.array([0, 1234, 2500, 4000])
    exact = ExactGeodesics().distances(faust_mesh, sources)
    deviations = {}
    for backend in (HeatGeodesics(), FastMarchingGeodesics(), DijkstraGeodesics()):
        d = backend.distances(faust_mesh, sources)
        assert d.shape == (4, faust_mesh.n_vertices)
        np.testing.assert_allclose(d[np.arange(4), sources], 0, atol=1e-9)
        near = (exact > 0) & (exact < 0.25)  # the range of the error curves (unit-area mesh)
        deviations[backend.name] = (np.abs(d - exact).mean(), np.mean((d - exact)[near] / exact[near]))
    for name, (mean_abs, rel_bias) in deviations.items():
        print(f"{name:16s} mean |d - exact| = {mean_abs:.4f}, relative bias below 0.25 = {rel_bias:+.4f}")
    assert deviations[HeatGeodesics().name][0] < 0.02
    assert deviations["fast_marching"][0] < 0.02
    # Edge paths are surface paths: Dijkstra never underestimates and overestimates by a few percent.
    dijkstra = DijkstraGeodesics().distances(faust_mesh, sources)
    assert np.all(dijkstra >= exact - 1e-9)
    assert 0.01 < deviations["dijkstra"][1] < 0.15


def test_heat_does_not_depend_on_block_size():
    sphere = icosphere(2)
    sources = np.arange(0, sphere.n_vertices, 7)
    whole = HeatGeodesics().distances(sphere, sources)
    blocked = HeatGeodesics(block_bytes=1).distances(sphere, sources)  # one source per block
    np.testing.assert_allclose(blocked, whole, atol=1e-10)


def test_other_component_is_infinitely_far():
    a, b = icosphere(1), icosphere(1)
    two = Mesh(np.concatenate([a.vertices, b.vertices + 5.0]), np.concatenate([a.faces, b.faces + a.n_vertices]))
    for backend in (HeatGeodesics(), DijkstraGeodesics()):
        d = backend.distances(two, np.array([0]))
        assert np.all(np.isfinite(d[0, : a.n_vertices])) and np.all(np.isinf(d[0, a.n_vertices :]))


def test_pair_distances_match_full_rows(rng):
    sphere = icosphere(3)
    backend = DijkstraGeodesics()
    full = backend.distances(sphere, np.arange(sphere.n_vertices))
    a = rng.integers(0, sphere.n_vertices, 300)
    b = rng.integers(0, sphere.n_vertices, 300)
    b[:20] = a[:20]
    expected = full[a, b]
    np.testing.assert_allclose(pair_distances(backend, sphere, a, b), expected)
    tiny_blocks = pair_distances(backend, sphere, a, b, block_bytes=1)
    np.testing.assert_allclose(tiny_blocks, expected)
    cached = pair_distances(backend, sphere, a, b, cache=GeodesicCache())
    np.testing.assert_allclose(cached, expected, rtol=1e-6)
    assert np.all(pair_distances(backend, sphere, a[:20], b[:20]) == 0)


def test_pair_distances_are_measured_from_the_second_vertex(rng):
    """d(a, b) is the row at b whatever else is asked for or cached: the heat method is not symmetric,
    so a map's score must not depend on which rows the other maps of a run needed."""
    sphere = icosphere(3)
    backend = HeatGeodesics()
    a = rng.integers(0, sphere.n_vertices, 200)
    b = rng.integers(0, sphere.n_vertices, 200)
    rows_at_b = backend.distances(sphere, b).astype(np.float32).astype(np.float64)
    expected = np.where(a == b, 0.0, rows_at_b[np.arange(a.size), a])
    alone = pair_distances(backend, sphere, a, b)
    warm = GeodesicCache()
    pair_distances(backend, sphere, b, a, cache=warm)  # another map first: rows at a, in other blocks
    among_others = pair_distances(backend, sphere, a, b, cache=warm)
    np.testing.assert_array_equal(alone, expected)
    np.testing.assert_array_equal(among_others, alone)
    assert not np.allclose(pair_distances(backend, sphere, b, a), alone, rtol=1e-9, atol=0)  # not symmetric


def test_cache_on_disk_is_reused(tmp_path):
    sphere = icosphere(2)
    a, b = np.array([0, 5, 9]), np.array([30, 31, 32])
    first = CountingBackend(DijkstraGeodesics())
    d1 = pair_distances(first, sphere, a, b, cache=GeodesicCache(root=tmp_path))
    second = CountingBackend(DijkstraGeodesics())
    d2 = pair_distances(second, sphere, a, b, cache=GeodesicCache(root=tmp_path))
    assert first.calls == 3 and second.calls == 0
    np.testing.assert_array_equal(d1, d2)


def test_bad_input_is_rejected():
    sphere = icosphere(1)
    with pytest.raises(GeodesicError, match="indices span"):
        DijkstraGeodesics().distances(sphere, np.array([sphere.n_vertices]))
    with pytest.raises(GeodesicError, match="integer"):
        HeatGeodesics().distances(sphere, np.array([0.5]))
    with pytest.raises(GeodesicError, match="differ in length"):
        pair_distances(DijkstraGeodesics(), sphere, np.array([0, 1]), np.array([2]))
    with pytest.raises(GeodesicError, match="t_coef"):
        HeatGeodesics(t_coef=0)
