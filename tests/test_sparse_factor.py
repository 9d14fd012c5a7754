"""Sparse factorization back-ends: every available one gives the SuperLU eigenpairs and geodesics to
round-off, with the sign rule and determinism kept. Under CI (``CI`` set) CHOLMOD must be installed, so
both paths are always tested there (``.ci/run`` installs the ``fast`` extra)."""

import os
import sys
import warnings

import numpy as np
import pytest
import scipy.sparse as sp

from elastic_bench.bases.eigen import smallest_eigenpairs
from elastic_bench.bases.elastic import ElasticBasis
from elastic_bench.bases.laplace import LaplaceBeltramiBasis, cotan_laplacian
from elastic_bench.evaluation.geodesics import HeatGeodesics
from elastic_bench.core.mesh import Mesh
from elastic_bench.core.sparse_factor import BACKENDS, ENV_VAR, FactorError, available_backends, factorize, resolve_backend
from meshes import icosphere


def test_ci_has_every_backend():
    if os.environ.get("CI"):
        assert available_backends() == BACKENDS, "CI must install the 'fast' extra (CHOLMOD)"
    assert available_backends()[-1] == "superlu"


@pytest.fixture(scope="module")
def lumpy():
    """A unit-area ellipsoid with seeded radial noise: no symmetry, so no repeated eigenvalues and no ties
    for the sign rule's largest entry."""
    sphere = icosphere(3)
    v = sphere.vertices * np.array([1.0, 1.3, 0.8])
    v = v * (1.0 + 0.02 * np.random.default_rng(7).standard_normal((len(v), 1)))
    return Mesh(v, sphere.faces, "lumpy").validate().normalized()


@pytest.fixture(params=available_backends())
def backend(request, monkeypatch):
    monkeypatch.setenv(ENV_VAR, request.param)
    return request.param


def _relative_gaps(values):
    gaps = np.minimum(np.diff(values, prepend=-np.inf), np.diff(values, append=np.inf))
    return gaps / np.abs(values).max()


@pytest.mark.parametrize("kind", ["lb", "elastic"])
def test_each_backend_gives_the_superlu_eigenpairs(lumpy, backend, monkeypatch, kind):
    builder = LaplaceBeltramiBasis(k=30) if kind == "lb" else ElasticBasis(k=30)
    basis = builder.compute(lumpy)
    monkeypatch.setenv(ENV_VAR, "superlu")
    reference = builder.compute(lumpy)
    scale = np.abs(reference.eigenvalues).max()
    assert np.abs(basis.eigenvalues - reference.eigenvalues).max() <= 1e-10 * scale
    separated = _relative_gaps(reference.eigenvalues) > 1e-4  # eigenvectors are defined up to sign only there
    assert separated.sum() >= 25
    assert np.abs(basis.functions[..., separated] - reference.functions[..., separated]).max() <= 1e-7


def test_sign_rule_and_determinism_are_kept(lumpy, backend):
    stiffness, mass = cotan_laplacian(lumpy), lumpy.mass("voronoi")
    values, vectors = smallest_eigenpairs(stiffness, mass, 20, -1e-2, backend=backend)
    again = smallest_eigenpairs(stiffness, mass, 20, -1e-2, backend=backend)
    assert np.array_equal(values, again[0]) and np.array_equal(vectors, again[1])
    largest = vectors[np.argmax(np.abs(vectors), axis=0), np.arange(20)]
    assert np.all(largest > 0)
    assert np.allclose(vectors.T @ (mass[:, None] * vectors), np.eye(20), atol=1e-10)


def test_heat_geodesics_agree_across_backends(lumpy, backend, monkeypatch):
    sources = np.array([0, 100, 500])
    rows = HeatGeodesics().distances(lumpy, sources)
    monkeypatch.setenv(ENV_VAR, "superlu")
    reference = HeatGeodesics().distances(lumpy, sources)
    assert np.abs(rows - reference).max() <= 1e-9 * reference.max()


def test_factor_solves_matrices_and_vectors(backend, rng):
    a = sp.random(200, 200, density=0.03, random_state=0)
    spd = (a @ a.T + sp.identity(200)).tocsc()
    b = rng.standard_normal((200, 4))
    factor = factorize(spd, backend)
    assert factor.backend == backend and factor.shape == (200, 200)
    assert np.abs(spd @ factor.solve(b) - b).max() <= 1e-10
    assert np.abs(spd @ factor.solve(b[:, 0]) - b[:, 0]).max() <= 1e-10


def test_a_matrix_that_is_not_positive_definite_is_still_solved(backend):
    """Round-off can make a nearly singular matrix indefinite: CHOLMOD's LDL^T solves it, or SuperLU takes over."""
    indefinite = sp.diags([2.0, -1.0, 3.0]).tocsc()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        factor = factorize(indefinite, backend)
    assert np.allclose(factor.solve(np.array([2.0, -1.0, 3.0])), 1.0)


def test_without_the_extra_superlu_does_everything(lumpy, monkeypatch):
    """The README's first command installs no extra: with scikit-sparse not importable, SuperLU is the default."""
    monkeypatch.delenv(ENV_VAR, raising=False)
    monkeypatch.setitem(sys.modules, "sksparse", None)
    monkeypatch.setitem(sys.modules, "sksparse.cholmod", None)
    assert available_backends() == ("superlu",) and factorize(sp.identity(3, format="csc")).backend == "superlu"
    assert LaplaceBeltramiBasis(k=5).compute(lumpy).k == 5
    with pytest.raises(FactorError, match="'cholmod' is not installed .*libsuitesparse-dev"):
        resolve_backend("cholmod")


def test_bad_backends_are_one_line_errors(monkeypatch):
    with pytest.raises(FactorError, match="unknown sparse factorization back-end 'mumps'"):
        resolve_backend("mumps")
    monkeypatch.setenv(ENV_VAR, "pardiso")
    with pytest.raises(FactorError, match="unknown .* 'pardiso'"):
        factorize(sp.identity(3, format="csc"))
    with pytest.raises(FactorError, match="non-square"):
        factorize(sp.csc_matrix(np.ones((2, 3))), "superlu")


def test_the_basis_cache_keeps_the_backends_apart(lumpy, monkeypatch, tmp_path):
    """A CHOLMOD basis is never handed to a SuperLU run (ZoomOut amplifies round-off); SuperLU keeps the old keys."""
    from elastic_bench.bases.cache import BasisCache

    cache, builder = BasisCache(tmp_path), LaplaceBeltramiBasis(k=5)
    monkeypatch.setenv(ENV_VAR, "superlu")
    default_key = cache.key(builder, lumpy)
    monkeypatch.delenv(ENV_VAR)
    assert cache.key(builder, lumpy) == default_key
    if "cholmod" not in available_backends():
        return
    monkeypatch.setenv(ENV_VAR, "cholmod")
    assert cache.key(builder, lumpy) != default_key
