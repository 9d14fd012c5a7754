"""The eigensolvers of :mod:`elastic_bench.bases.eigen`: Lanczos with partial reorthogonalization (``"lanczos"``)
gives ARPACK's eigenpairs to round-off; it declines (None, then ARPACK) where it has not converged."""

import re

import numpy as np
import pytest
import scipy.sparse as sp

from elastic_bench.bases import eigen
from elastic_bench.bases.elastic import ElasticBasis
from elastic_bench.bases.shell import shell_hessian
from elastic_bench.core.mesh import load_mesh
from elastic_bench.core.sparse_factor import available_backends
from meshes import box


def test_lanczos_finds_the_largest_eigenpairs_of_a_known_spectrum():
    rng = np.random.default_rng(1)
    n, k = 400, 25
    values = np.sort(1.0 / (np.arange(1, n + 1) + rng.uniform(-0.3, 0.3, n)))  # a shift-inverted spectrum
    q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    matrix = (q * values) @ q.T
    found = eigen.lanczos_largest(lambda v: matrix @ v, eigen.fixed_start_vector(n), k)
    assert found is not None
    theta, vectors = found
    np.testing.assert_allclose(theta, values[-k:], rtol=1e-12)
    np.testing.assert_allclose(vectors.T @ vectors, np.eye(k), atol=1e-12)
    np.testing.assert_allclose(matrix @ vectors, vectors * theta, atol=1e-10)


def test_lanczos_declines_when_it_cannot_converge():
    n = 300
    values = np.linspace(1.0, 1.001, n)  # a cluster: nothing converges in a few steps
    assert eigen.lanczos_largest(lambda v: values * v, eigen.fixed_start_vector(n), 20, max_steps=40) is None


def test_unknown_solver():
    with pytest.raises(ValueError, match="unknown eigensolver"):
        eigen.smallest_eigenpairs(sp.identity(10, format="csc"), np.ones(10), 3, -1.0, solver="primme")


@pytest.mark.parametrize("backend", available_backends())
def test_lanczos_equals_arpack_on_the_elastic_problem(backend):
    """The creased box's shell Hessian (unit area), 36 eigenpairs: eigenvalues to 1e-9 relative, the same
    eigenspaces (the box is symmetric, so bases of a repeated eigenvalue may differ: compare projectors)."""
    mesh = box(2).normalized()
    builder = ElasticBasis(k=30)
    hessian = shell_hessian(mesh.vertices, mesh.faces, builder.bending_weight)
    mass = np.tile(mesh.mass(builder.mass), 3)
    shift = builder.shift / mesh.total_area
    ref_values, ref_vectors = eigen.smallest_eigenpairs(hessian, mass, 36, shift, backend)
    values, vectors = eigen.smallest_eigenpairs(hessian, mass, 36, shift, backend, solver="lanczos")
    np.testing.assert_allclose(values[6:], ref_values[6:], rtol=1e-9)
    assert np.abs(values[:6]).max() < 1e-6
    np.testing.assert_allclose(vectors.T @ (mass[:, None] * vectors), np.eye(36), atol=1e-9)
    # the span of the elastic modes: M-orthogonal projectors agree
    w, wr = np.sqrt(mass)[:, None] * vectors[:, 6:], np.sqrt(mass)[:, None] * ref_vectors[:, 6:]
    assert np.linalg.norm(w @ w.T - wr @ wr.T, 2) < 1e-6


@pytest.mark.slow
def test_lanczos_equals_arpack_on_faust(shared_data):
    """FAUST tr_reg_000, k = 60 projected modes: no symmetry, so the functions themselves agree."""
    mesh = load_mesh(shared_data / "faust_5k" / "vtx_5k" / "tr_reg_000.off")
    ref = ElasticBasis(k=60).compute(mesh)
    got = ElasticBasis(k=60).compute(mesh, solver="lanczos")
    np.testing.assert_allclose(got.eigenvalues, ref.eigenvalues, rtol=1e-9)
    assert np.abs(got.functions - ref.functions).max() < 1e-6 * np.abs(ref.functions).max()


@pytest.mark.slow
def test_bases_benchmark_compares_the_solvers(capsys):
    from elastic_bench.bench import bases

    assert bases.main(["--sizes", "1k", "--k", "6", "--solvers", "arpack", "lanczos", "--no-bare"]) == 0
    table = capsys.readouterr().out
    rows = re.findall(r"\n +1k +\w+ +lanczos +1026 .*", table)
    assert len(rows) == len(available_backends())


@pytest.mark.slow
def test_bases_benchmark_compares_the_zoomout_maps(shared_data, capsys):
    from elastic_bench.bench import bases

    assert bases.main(["--sizes", "1k", "--k", "24", "--solvers", "arpack", "lanczos", "--no-bare", "--backends", "superlu",
                       "--zoomout-pair", "tr_reg_080", "tr_reg_081", "--data-root", str(shared_data)]) == 0
    lines = [line for line in capsys.readouterr().out.splitlines() if "zoomout tr_reg_080 -> tr_reg_081" in line]
    assert len(lines) == 2 and "arpack: maps equal to arpack's on 100.00%" in lines[0]
