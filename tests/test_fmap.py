"""Functional-map algebra in non-orthogonal bases: identities, the orthonormalized fast path, Eq. 14."""

import numpy as np
import pytest

from elastic_bench.core import fmap as fm
from elastic_bench.bases.laplace import LaplaceBeltramiBasis
from elastic_bench.core.basis import Basis, BasisError
from elastic_bench.core.knn import nearest_neighbors
from elastic_bench.core.mesh import Mesh
from elastic_bench.core.validation import check_reduced_mass
from meshes import icosphere

K = 30


@pytest.fixture(scope="module")
def lb_pair():
    """LB bases of a sphere and of a rotated ellipsoid with the same connectivity (642 vertices)."""
    mesh1 = icosphere(3).normalized()
    rot = np.linalg.qr(np.random.default_rng(1).normal(size=(3, 3)))[0]
    mesh2 = Mesh(mesh1.vertices @ rot.T * [1.0, 1.1, 0.9], mesh1.faces, "ellipsoid").normalized()
    return LaplaceBeltramiBasis(k=K).compute(mesh1), LaplaceBeltramiBasis(k=K).compute(mesh2)


def mixed(basis: Basis, seed: int) -> Basis:
    """A nested non-orthogonal basis: Phi U with U upper triangular (span of the first k kept)."""
    rng = np.random.default_rng(seed)
    u = np.eye(basis.k) + np.triu(0.3 * rng.normal(size=(basis.k, basis.k)), 1) / np.sqrt(basis.k)
    u *= rng.uniform(0.5, 2.0, size=basis.k)  # unequal column norms
    return Basis(basis.functions @ u, basis.mass, basis.eigenvalues, "mixed")


def vector(basis: Basis, seed: int) -> Basis:
    """A 3-channel non-orthogonal basis built from a scalar one and fixed smooth fields."""
    rng = np.random.default_rng(seed)
    phi = basis.functions[:, 0, :]
    channels = [phi @ (np.eye(basis.k) + 0.2 * np.triu(rng.normal(size=(basis.k,) * 2), 1) / np.sqrt(basis.k)) for _ in range(3)]
    functions = np.stack(channels, axis=1) * rng.uniform(0.5, 1.5, size=(1, 3, 1))
    return Basis(np.ascontiguousarray(functions), basis.mass, basis.eigenvalues, "vector")


@pytest.fixture(scope="module", params=["lb", "mixed", "vector"])
def bases(request, lb_pair):
    b1, b2 = lb_pair
    if request.param == "mixed":
        return mixed(b1, 2), mixed(b2, 3)
    if request.param == "vector":
        return vector(b1, 2), vector(b2, 3)
    return b1, b2


@pytest.fixture(scope="module")
def some_map(lb_pair):
    """A plausible vertex map: the identity (same connectivity) with 10% of the images randomized."""
    rng = np.random.default_rng(4)
    n = lb_pair[0].n_vertices
    p2p = np.arange(n)
    swap = rng.choice(n, n // 10, replace=False)
    p2p[swap] = rng.integers(0, n, swap.size)
    return p2p


def test_pseudo_inverse_is_a_left_inverse(bases):
    b1, _ = bases
    np.testing.assert_allclose(fm.pseudo_inverse(b1, 20) @ b1.stacked(20), np.eye(20), atol=1e-9)


def test_identity_map_gives_identity_fmap(bases):
    b1, _ = bases
    np.testing.assert_allclose(fm.fmap_from_vertex_map(np.arange(b1.n_vertices), b1, b1, 20), np.eye(20), atol=1e-9)


def test_adjoint_is_adjoint_for_the_reduced_masses(bases, rng):
    b1, b2 = bases
    g1, g2 = b1.gram(15), b2.gram(15)
    c = rng.normal(size=(15, 15))
    a, b = rng.normal(size=15), rng.normal(size=15)
    assert (c @ a) @ g1 @ b == pytest.approx(a @ g2 @ (fm.adjoint(c, g1, g2) @ b), rel=1e-9)


def test_hilbert_schmidt_norm(bases, rng):
    b1, b2 = bases
    g1, g2 = b1.gram(12), b2.gram(12)
    c = rng.normal(size=(12, 12))
    L1, L2 = np.linalg.cholesky(g1), np.linalg.cholesky(g2)
    expected = np.linalg.norm(fm.to_orthonormal_fmap(c, L1, L2))
    assert fm.hilbert_schmidt_norm(c, g1, g2) == pytest.approx(expected, rel=1e-10)
    if b1.kind == "lb":
        assert fm.hilbert_schmidt_norm(c, g1, g2) == pytest.approx(np.linalg.norm(c), rel=1e-8)


def test_orthonormalized_basis_is_orthonormal_and_nested(bases):
    b1, _ = bases
    psi, L = fm.orthonormalize(b1, K)
    np.testing.assert_allclose(psi.gram(), np.eye(K), atol=1e-9)
    np.testing.assert_allclose(L @ L.T, b1.gram(K), atol=1e-10)
    psi10, _ = fm.orthonormalize(b1, 10)
    np.testing.assert_allclose(psi10.functions, psi.functions[:, :, :10], atol=1e-10)


def test_orthonormal_fmap_round_trip_and_fmap_equivalence(bases, some_map):
    b1, b2 = bases
    (psi1, L1), (psi2, L2) = fm.orthonormalize(b1), fm.orthonormalize(b2)
    for k in (8, 25):
        c = fm.fmap_from_vertex_map(some_map, b1, b2, k)
        ct = fm.orthonormal_fmap_from_vertex_map(some_map, psi1, psi2, k)
        np.testing.assert_allclose(fm.to_orthonormal_fmap(c, L1, L2), ct, atol=1e-9)
        np.testing.assert_allclose(fm.from_orthonormal_fmap(ct, L1, L2), c, atol=1e-8)


def _sqdist(queries, points):
    return (queries**2).sum(1)[:, None] - 2 * queries @ points.T + (points**2).sum(1)[None, :]


@pytest.mark.parametrize("regularized", [True, False])
def test_explicit_formulas_equal_fast_path(bases, some_map, regularized):
    """Eq. 13 / Eq. 16 on Phi and ZoomOut's Eq. 14 on Psi have the same distances, so the same maps."""
    b1, b2 = bases
    (psi1, L1), (psi2, L2) = fm.orthonormalize(b1), fm.orthonormalize(b2)
    c = fm.fmap_from_vertex_map(some_map, b1, b2, 20)
    ct = fm.to_orthonormal_fmap(c, L1, L2)
    explicit = _sqdist(*fm.vertex_map_embeddings(c, b1, b2, regularized))
    fast = _sqdist(*fm.orthonormal_vertex_map_embeddings(ct, psi1, psi2, regularized))
    np.testing.assert_allclose(explicit, fast, atol=1e-8 * np.abs(fast).max())
    np.testing.assert_array_equal(
        fm.vertex_map_from_fmap(c, b1, b2, regularized), fm.orthonormal_vertex_map(ct, psi1, psi2, regularized)
    )


def test_orthonormal_basis_reduces_to_zoomout_eq14(lb_pair, some_map):
    b1, b2 = lb_pair
    phi1, phi2, m1 = b1.functions[:, 0, :20], b2.functions[:, 0, :20], b1.mass
    c = fm.fmap_from_vertex_map(some_map, b1, b2, 20)
    np.testing.assert_allclose(c, phi1.T @ (m1[:, None] * phi2[some_map]), atol=1e-10)
    np.testing.assert_array_equal(fm.vertex_map_from_fmap(c, b1, b2, True), nearest_neighbors(phi1, phi2 @ c.T))
    np.testing.assert_array_equal(fm.vertex_map_from_fmap(c, b1, b2, False), nearest_neighbors(phi1 @ c, phi2))


def test_same_shape_identity_fmap_recovers_identity_map(bases):
    b1, _ = bases
    for regularized in (True, False):
        p2p = fm.vertex_map_from_fmap(np.eye(K), b1, b1, regularized)
        np.testing.assert_array_equal(p2p, np.arange(b1.n_vertices))


def test_landmark_fmap(bases, rng):
    b1, _ = bases
    k = 6
    lm = np.repeat(rng.choice(b1.n_vertices, 12, replace=False)[:, None], 2, axis=1)
    np.testing.assert_allclose(fm.landmark_fmap(lm, b1, b1, k), np.eye(k), atol=1e-8)
    # Underdetermined (fewer landmark values than k): the landmark equations still hold exactly.
    few = lm[: max(1, 4 // b1.n_channels)]
    c = fm.landmark_fmap(few, b1, b1, 10)
    g = b1.functions[few[:, 1], :, :10].reshape(-1, 10)
    np.testing.assert_allclose(c @ g.T, b1.functions[few[:, 0], :, :10].reshape(-1, 10).T, atol=1e-8)
    with pytest.raises(BasisError, match="k=99 exceeds"):
        fm.landmark_fmap(lm, b1, b1, 99)


def test_landmark_fmap_aligning_deltas_maps_landmarks_to_their_partners(bases, lb_pair, rng):
    """align="deltas": with k landmark values (exactly determined) C12 M2k^{-1} G^T = M1k^{-1} F^T holds,
    so the regularized vertex map (Eq. 13) sends each source landmark to its partner, in every basis;
    aligning the raw values (Eq. 15 as printed) does so only in orthonormal bases."""
    b1, b2 = bases
    k = 12
    count = k // b1.n_channels
    landmarks = np.stack([rng.choice(b1.n_vertices, count, replace=False), rng.choice(b2.n_vertices, count, replace=False)], 1)
    c = fm.landmark_fmap(landmarks, b1, b2, k, align="deltas")
    f = b1.functions[landmarks[:, 0], :, :k].reshape(-1, k)
    g = b2.functions[landmarks[:, 1], :, :k].reshape(-1, k)
    np.testing.assert_allclose(c @ np.linalg.solve(b2.gram(k), g.T), np.linalg.solve(b1.gram(k), f.T), atol=1e-7)
    p2p = fm.vertex_map_from_fmap(c, b1, b2)
    np.testing.assert_array_equal(p2p[landmarks[:, 0]], landmarks[:, 1])
    values = fm.landmark_fmap(landmarks, b1, b2, k, align="values")
    if b1 is lb_pair[0]:  # orthonormal: the two alignments are the same
        np.testing.assert_allclose(values, c, atol=1e-8)
    with pytest.raises(ValueError, match="align must be one of"):
        fm.landmark_fmap(landmarks, b1, b2, k, align="nope")


def test_rank_deficient_reduced_mass_is_reported(lb_pair):
    b1, _ = lb_pair
    f = b1.functions.copy()
    f[:, :, 12] = f[:, :, 3] + 1e-6 * f[:, :, 12]  # condition number ~1e12 from k = 13 on
    bad = Basis(f, b1.mass, b1.eigenvalues, "bad")
    with pytest.raises(BasisError, match=r"bad basis at k=30 is ill-conditioned \(condition number .*Use k <= 12"):
        fm.orthonormalize(bad)
    f[:, :, 12] = 0.0  # exactly singular
    zero = Basis(f, b1.mass, b1.eigenvalues, "zero")
    with pytest.raises(BasisError, match="zero basis at k=30 is rank deficient.*Use k <= 12"):
        check_reduced_mass(zero.gram(), "zero basis", fm.MAX_CONDITION, BasisError)
    with pytest.raises(BasisError, match="Cholesky factorization of the reduced mass of the zero basis at k=30 failed"):
        fm.reduced_mass_cholesky(zero, max_condition=np.inf)
    fm.orthonormalize(zero, k=12)  # the first 12 functions are fine


@pytest.mark.parametrize(
    "p2p, message",
    [
        (np.zeros(5, int), "expected one target vertex per source vertex"),
        (np.full(642, 642), r"indices span \[642, 642\] but the target has 642"),
        (np.full(642, -1), "wrong index base"),
        (np.full(642, 0.5), "must be integer indices"),
    ],
)
def test_bad_vertex_map(lb_pair, p2p, message):
    b1, b2 = lb_pair
    with pytest.raises(ValueError, match=message):
        fm.fmap_from_vertex_map(p2p, b1, b2, 5)


def test_k_larger_than_basis(lb_pair, some_map):
    b1, b2 = lb_pair
    with pytest.raises(BasisError, match="asked for 31 functions"):
        fm.fmap_from_vertex_map(some_map, b1, b2, K + 1)
    with pytest.raises(BasisError, match="asked for 31 functions"):
        fm.orthonormalize(b1, K + 1)
