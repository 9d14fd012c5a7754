"""Laplace-Beltrami basis: orthonormality, sphere multiplicities, constant handling, determinism."""

import numpy as np
import pytest

from elastic_bench.bases.laplace import LaplaceBeltramiBasis, cotan_laplacian
from elastic_bench.core.basis import BasisError
from elastic_bench.core.mesh import load_mesh
from tests.meshes import icosphere, open_grid


@pytest.fixture(scope="module")
def sphere():
    return icosphere(3).normalized()


def test_cotan_laplacian_is_symmetric_psd_with_constant_kernel(sphere):
    w = cotan_laplacian(sphere)
    assert abs(w - w.T).max() < 1e-12
    np.testing.assert_allclose(w @ np.ones(sphere.n_vertices), 0, atol=1e-10)
    x = np.random.default_rng(0).normal(size=sphere.n_vertices)
    assert x @ (w @ x) > 0


def test_cotan_laplacian_is_exact_on_linear_functions_of_a_flat_grid():
    grid = open_grid(6, 5)
    flat = grid.__class__(grid.vertices * [1, 1, 0], grid.faces, "flat")
    w = cotan_laplacian(flat)
    interior = np.flatnonzero(~np.isin(np.arange(flat.n_vertices), flat.boundary_edges))
    for coordinate in (0, 1):
        np.testing.assert_allclose((w @ flat.vertices[:, coordinate])[interior], 0, atol=1e-12)


def test_lb_basis_is_mass_orthonormal_with_sphere_multiplicities(sphere):
    basis = LaplaceBeltramiBasis(k=16).compute(sphere)
    assert basis.functions.shape == (sphere.n_vertices, 1, 16) and basis.kind == "lb"
    np.testing.assert_allclose(basis.gram(), np.eye(16), atol=1e-8)
    ev = basis.eigenvalues
    assert abs(ev[0]) < 1e-8 and np.ptp(basis.functions[:, 0, 0]) < 1e-8
    # l(l+1)/R^2 with multiplicities 1, 3, 5, 7 on a sphere.
    groups = [ev[0:1], ev[1:4], ev[4:9], ev[9:16]]
    for l, group in enumerate(groups[1:], start=1):
        assert np.ptp(group) / group.mean() < 0.02
        assert group.mean() / groups[1].mean() == pytest.approx(l * (l + 1) / 2, rel=0.03)
    assert ev[9:16].max() < ev[4:9].min() * 2.5


def test_drop_constant_and_determinism(sphere):
    kept = LaplaceBeltramiBasis(k=10).compute(sphere)
    dropped = LaplaceBeltramiBasis(k=9, drop_constant=True).compute(sphere)
    np.testing.assert_allclose(dropped.eigenvalues, kept.eigenvalues[1:], rtol=1e-8)
    again = LaplaceBeltramiBasis(k=10).compute(sphere)
    np.testing.assert_array_equal(kept.functions, again.functions)
    big = np.abs(kept.functions[:, 0, :]).argmax(axis=0)
    assert (kept.functions[big, 0, np.arange(10)] > 0).all()


def test_bad_requests(sphere):
    basis = LaplaceBeltramiBasis(k=6).compute(sphere)
    with pytest.raises(BasisError, match="asked for 7"):
        basis.truncate(7)
    with pytest.raises(BasisError, match="k must be positive"):
        LaplaceBeltramiBasis(k=0)
    with pytest.raises(BasisError, match=f"exceed the {sphere.n_vertices - 1} that a mesh of {sphere.n_vertices}"):
        LaplaceBeltramiBasis(k=sphere.n_vertices).compute(sphere)


@pytest.mark.realdata
def test_lb_on_faust_shape(shared_data):
    mesh = load_mesh(shared_data / "faust_5k" / "vtx_5k" / "tr_reg_000.off")
    basis = LaplaceBeltramiBasis(k=30).compute(mesh)
    np.testing.assert_allclose(basis.gram(), np.eye(30), atol=1e-8)
    assert np.all(np.diff(basis.eigenvalues) >= -1e-9) and basis.eigenvalues[1] > 1
