"""Elastic basis: eigenpairs, rigid-mode check, projected and vector variants, determinism, real data."""

import re

import numpy as np
import pytest
import scipy.linalg as sla

from elastic_bench.bases.cache import BasisCache
from elastic_bench.bases.elastic import ElasticBasis, check_gram_rank, gram_condition
from elastic_bench.bases.shell import shell_hessian
from elastic_bench.core.basis import Basis, BasisError
from elastic_bench.core.mesh import Mesh, load_mesh
from meshes import box, icosphere, open_grid


def rigid_motions(vertices):
    """(3n, 6) translations and infinitesimal rotations in block dof order."""
    fields = [np.tile(np.eye(3)[c], (len(vertices), 1)) for c in range(3)]
    fields += [np.cross(np.eye(3)[c], vertices) for c in range(3)]
    return np.stack([f.T.ravel() for f in fields], 1)


@pytest.fixture(scope="module")
def shape():
    """A creased closed shape at unit area (the setting the defaults are calibrated for)."""
    return box(2).normalized()


@pytest.fixture(scope="module")
def vector_basis(shape):
    return ElasticBasis(k=30, vector=True).compute(shape)


def test_vector_basis_solves_the_generalized_eigenproblem(shape, vector_basis):
    psi, mbar = vector_basis.stacked(), vector_basis.stacked_mass()
    h = shell_hessian(shape.vertices, shape.faces, bending_weight=1e-4)
    residual = h @ psi - mbar[:, None] * psi * vector_basis.eigenvalues
    assert np.abs(residual).max() <= 1e-8 * abs(h).max()
    assert vector_basis.kind == "elastic_vector" and vector_basis.functions.shape == (shape.n_vertices, 3, 30)


def test_vector_basis_is_mbar_orthonormal(vector_basis):
    np.testing.assert_allclose(vector_basis.gram(), np.eye(vector_basis.k), atol=1e-9)


@pytest.mark.slow
def test_eigenvalues_are_the_smallest_non_rigid_ones(shape, vector_basis):
    """Against a dense solve: no eigenvalue (nor a copy of a repeated one) is skipped, the 6 rigid ones are dropped."""
    h = shell_hessian(shape.vertices, shape.faces, bending_weight=1e-4).toarray()
    dense = sla.eigh(h, np.diag(vector_basis.stacked_mass()), eigvals_only=True)
    np.testing.assert_allclose(vector_basis.eigenvalues, dense[6:36], rtol=1e-8)
    assert vector_basis.eigenvalues[0] > 1e3 * ElasticBasis().zero_mode_tol


def test_modes_are_orthogonal_to_the_rigid_motions(shape, vector_basis):
    coupling = rigid_motions(shape.vertices).T @ (vector_basis.stacked_mass()[:, None] * vector_basis.stacked())
    assert np.abs(coupling).max() < 1e-8


def test_projected_basis_is_the_normal_component_with_a_full_reduced_mass(shape, vector_basis):
    projected = ElasticBasis(k=30).compute(shape)
    assert projected.kind == "elastic" and projected.functions.shape == (shape.n_vertices, 1, 30)
    expected = np.einsum("vc,vck->vk", shape.vertex_normals, vector_basis.functions)
    np.testing.assert_allclose(projected.functions[:, 0], expected, atol=1e-12)
    np.testing.assert_array_equal(projected.eigenvalues, vector_basis.eigenvalues)
    gram = projected.gram()
    off_diagonal = gram - np.diag(np.diag(gram))
    assert np.abs(off_diagonal).max() > 0.05 * np.diag(gram).max()
    report = check_gram_rank(projected)
    assert report.full_rank and report.condition > 1.5


def test_two_runs_give_identical_results(shape):
    builder = ElasticBasis(k=20)
    a, b = builder.compute(shape), builder.compute(Mesh(shape.vertices.copy(), shape.faces.copy()))
    np.testing.assert_array_equal(a.functions, b.functions)
    np.testing.assert_array_equal(a.eigenvalues, b.eigenvalues)


def test_eigenvalues_scale_with_the_mesh(shape):
    s = 3.0
    base = ElasticBasis(k=10, bending_weight=1e-3).compute(shape)
    scaled = ElasticBasis(k=10, bending_weight=1e-3 * s**2).compute(shape.scaled(s))
    np.testing.assert_allclose(scaled.eigenvalues, base.eigenvalues / s**2, rtol=1e-8)


def test_open_mesh_has_six_rigid_modes():
    grid = open_grid(9, 8).normalized()
    basis = ElasticBasis(k=10, vector=True).compute(grid)
    assert basis.eigenvalues[0] > 0


def test_disconnected_mesh_is_refused_with_the_kernel_size():
    a, b = icosphere(1), icosphere(1)
    two = Mesh(np.concatenate([a.vertices, b.vertices + 3.0]), np.concatenate([a.faces, b.faces + a.n_vertices]), "two_spheres")
    with pytest.raises(BasisError, match=r"two_spheres.*2 connected components.*12 rigid motions"):
        ElasticBasis(k=5).compute(two)


def test_degenerate_kernel_is_detected_after_the_solve():
    """A flat sheet without bending stiffness bends for free: far more than 6 near-zero modes."""
    flat = open_grid(6, 5, bump=0.0).normalized()
    with pytest.raises(BasisError, match=r"near-zero elastic modes.*exactly 6 rigid motions"):
        ElasticBasis(k=5, bending_weight=0.0).compute(flat)


@pytest.mark.parametrize(
    "params, message",
    [({"k": 0}, "k must be positive"), ({"shift": 0.0}, "negative"), ({"bending_weight": -1.0}, "bending_weight >= 0"),
     ({"mass": "lumpy"}, "mass must be one of")],
)
def test_bad_parameters_raise_when_the_builder_is_made(params, message):
    with pytest.raises(BasisError, match=message):
        ElasticBasis(**params)  # before any mesh is seen


@pytest.mark.parametrize("vector", [False, True])
def test_more_modes_than_the_mesh_allows_raise(shape, vector):
    builder = ElasticBasis(k=10_000, vector=vector)
    assert builder.max_k(shape.n_vertices) == (3 * shape.n_vertices - 7 if vector else shape.n_vertices - 1)
    with pytest.raises(BasisError, match="dofs"):
        builder.compute(shape)


def test_gram_check_flags_dependent_functions():
    rng = np.random.default_rng(0)
    phi = rng.standard_normal((50, 1, 4))
    phi[:, :, 3] = phi[:, :, 0] - 2 * phi[:, :, 1]
    basis = Basis(phi, np.ones(50), np.arange(4.0), "test")
    assert gram_condition(basis, 3).full_rank
    report = gram_condition(basis)
    assert report.rank == 3 and not report.full_rank
    with pytest.raises(BasisError, match="rank 3"):
        check_gram_rank(basis)


def test_cache_round_trip_keeps_kind_and_arrays(shape, tmp_path):
    cache = BasisCache(tmp_path)
    builder = ElasticBasis(k=8)
    first, second = cache.get(builder, shape), cache.get(builder, shape)
    assert second.kind == "elastic" and second.params == builder.params()
    np.testing.assert_array_equal(first.functions, second.functions)
    assert cache.key(builder, shape) != cache.key(ElasticBasis(k=8, vector=True), shape)


@pytest.mark.slow
def test_faust_shape_basis_drops_exactly_six_rigid_modes(shared_data):
    mesh = load_mesh(shared_data / "faust_5k" / "vtx_5k" / "tr_reg_000.off")
    basis = ElasticBasis(k=40, vector=True).compute(mesh)
    assert basis.functions.shape == (mesh.n_vertices, 3, 40)
    assert np.all(np.diff(basis.eigenvalues) >= 0) and basis.eigenvalues[0] > 1e3 * ElasticBasis().zero_mode_tol
    np.testing.assert_allclose(basis.gram(), np.eye(40), atol=1e-8)
    coupling = rigid_motions(mesh.vertices).T @ (basis.stacked_mass()[:, None] * basis.stacked())
    assert np.abs(coupling).max() < 1e-8
    projected = Basis(
        np.einsum("vc,vck->vk", mesh.vertex_normals, basis.functions)[:, None, :], basis.mass, basis.eigenvalues, "elastic"
    )
    assert check_gram_rank(projected).full_rank


@pytest.mark.slow
def test_bases_benchmark_runs_on_the_small_mesh(capsys):
    from elastic_bench.bench import bases

    assert bases.main(["--sizes", "1k", "--k", "6"]) == 0
    table = capsys.readouterr().out
    assert "assembly_s" in table and re.search(r"\n +1k +(superlu|cholmod) +arpack +1026 ", table)  # one row per back-end


def test_rigid_modes_are_told_by_the_gap_when_round_off_spreads_them():
    from elastic_bench.bases.elastic import rigid_modes_first

    camel = np.array([-1.275e-06, -3.355e-11, 1.397e-10, 1.631e-09, 9.184e-09, 1.146e-06, 2.493e-01, 2.701e-01])
    assert rigid_modes_first(camel, 1e-6)                                  # SHREC'20 camel_a: 6 modes, then a gap
    assert rigid_modes_first(np.r_[np.full(6, 1e-11), 0.2], 1e-6)          # the usual case
    assert not rigid_modes_first(np.r_[np.full(7, 1e-11), 0.2], 1e-6)      # a 7th free mode (flat, disconnected)
    assert not rigid_modes_first(np.r_[np.full(5, 1e-11), 5e-4, 0.2], 1e-6)  # a soft mode is not a rigid motion
