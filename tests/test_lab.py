"""LAB (elastic_bench/methods/lab/, elastic_bench/methods/lab/method.py): the Dirichlet-Steklov basis, its limit
as the disks shrink, exact landmarks, an isometric pair against its initializations, determinism and
clear errors for bad landmarks."""

import numpy as np
import pytest

from elastic_bench.methods.lab.basis import LandmarkAdaptedBasis
from elastic_bench.methods.lab.disks import LandmarkError
from elastic_bench.bases.laplace import LaplaceBeltramiBasis
from elastic_bench.core.correspondence import PairInputs
from elastic_bench.methods.lab.method import LandmarkAdaptedMatching
from elastic_bench.core.mesh import Mesh
from elastic_bench.core.sampling import farthest_points as _farthest
from tests.meshes import icosphere
from tests.test_smooth_shells import bumpy

SMALL_BASIS = dict(radius=0.08, k_steklov=6, k_interior=40, min_ring=10)
SMALL_METHOD = dict(k_start=10, k_step=10, n_shifts=60)


def farthest_points(vertices: np.ndarray, k: int, start: int) -> np.ndarray:
    everything = np.roll(np.arange(len(vertices)), -start)
    return everything[_farthest(vertices, everything, k)]


def poles(mesh: Mesh) -> np.ndarray:
    return np.array([int(np.argmax(mesh.vertices[:, 2])), int(np.argmin(mesh.vertices[:, 2]))])


def m_orthonormal(functions: np.ndarray, mass: np.ndarray) -> np.ndarray:
    return np.linalg.qr(np.sqrt(mass)[:, None] * functions)[0]


def bumpy_surface(directions: np.ndarray, seed: int = 0, amplitude: float = 0.25) -> np.ndarray:
    """Points of one smooth asymmetric closed surface (radial bumps over the sphere) in the given directions."""
    u = directions / np.linalg.norm(directions, axis=1, keepdims=True)
    centres = np.random.default_rng(seed).normal(size=(6, 3))
    centres /= np.linalg.norm(centres, axis=1, keepdims=True)
    radius = 1 + amplitude * np.exp(-4 * ((u[:, None, :] - centres[None]) ** 2).sum(-1)).sum(1)
    return u * radius[:, None] * [1.0, 0.8, 1.2]


@pytest.fixture(scope="module")
def isometric_pair():
    """One surface on two triangulations (an icosphere and a turned one: every vertex elsewhere), unit area;
    6 farthest-point landmarks on the source, each with the target vertex nearest to it. Returns the pair
    and the source positions on the target's scale (the truth of every source vertex)."""
    sphere = icosphere(3)
    c, s = np.cos(0.5), np.sin(0.5)
    turn = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ np.array([[1, 0, 0], [0, c, s], [0, -s, c]])
    source = Mesh(bumpy_surface(sphere.vertices), sphere.faces, "source").normalized()
    target = Mesh(bumpy_surface(sphere.vertices @ turn.T), sphere.faces, "target").normalized()
    landmarks = farthest_points(source.vertices, 6, 0)
    partners = np.array([np.argmin(np.linalg.norm(target.vertices - source.vertices[i], axis=1)) for i in landmarks])
    return PairInputs("pair", source, target, np.stack([landmarks, partners], 1)), source.vertices


def run_lab(pair: PairInputs, **method):
    builder = LandmarkAdaptedBasis(**SMALL_BASIS)
    stage = LandmarkAdaptedMatching(**{**SMALL_METHOD, **method})
    return stage(pair, builder.compute(pair.source), builder.compute(pair.target)), stage, builder


def test_steklov_functions_are_harmonic_vanish_on_other_rings_and_have_unit_energy():
    mesh = bumpy(1)
    basis = LandmarkAdaptedBasis(**SMALL_BASIS).build(mesh, farthest_points(mesh.vertices, 4, 0))
    w, f = basis.stiffness, basis.functions
    energy = f.T @ (w @ f)
    np.testing.assert_allclose(np.diag(energy), 1.0, rtol=1e-8)
    ns = basis.n_steklov
    assert np.abs(energy[:ns, ns:]).max() < 1e-8  # harmonic against zero-boundary: W-orthogonal
    assert np.abs((w @ f[:, :ns])[basis.cut.interior]).max() < 1e-8 * np.abs(w @ f[:, :ns]).max()
    for i, ring in enumerate(basis.cut.rings):
        others = [j for j in range(len(basis.cut.rings)) if j != i]
        for j in others:
            assert not f[basis.cut.rings[j], basis.steklov_slice(i)].any()
        assert np.all(np.diff(basis.steklov_values[i]) >= 0) and basis.steklov_values[i][0] > 0
    for disk in basis.cut.disks:
        assert not f[disk].any()


def test_landmark_free_interior_functions_approach_the_lb_ones_as_the_disks_shrink():
    """On a sphere with disks at the poles, the Dirichlet functions that vanish at the poles (x, y) tend to
    the LB ones: the angle to the LB span and the eigenvalue gap shrink with the radius."""
    mesh = icosphere(4).normalized()
    lb = LaplaceBeltramiBasis(k=4).compute(mesh)
    reference = m_orthonormal(lb.functions[:, 0, 1:4], lb.mass)
    sines, gaps = [], []
    for radius in (0.2, 0.1, 0.05, 0.03):
        basis = LandmarkAdaptedBasis(radius=radius, k_steklov=2, k_interior=3, min_ring=4).build(mesh, poles(mesh))
        interior = m_orthonormal(basis.functions[:, basis.n_steklov + 1:], lb.mass)
        s = np.linalg.svd(interior.T @ reference, compute_uv=False)
        sines.append(np.sqrt(max(0.0, 1 - s.min() ** 2)))
        gaps.append(basis.eigenvalues[basis.n_steklov + 1:].max() / lb.eigenvalues[1:].max() - 1)
    assert np.all(np.diff(sines) < 0) and np.all(np.diff(gaps) < 0), (sines, gaps)
    assert sines[-1] < 0.05 and gaps[-1] < 0.05, (sines, gaps)


def test_every_landmark_maps_to_its_partner_and_the_map_is_deterministic(isometric_pair):
    pair, _ = isometric_pair
    first, _, _ = run_lab(pair)
    second, _, _ = run_lab(pair)
    np.testing.assert_array_equal(first.p2p[pair.landmarks[:, 0]], pair.landmarks[:, 1])
    np.testing.assert_array_equal(first.p2p, second.p2p)
    assert first.p2p.shape == (pair.source.n_vertices,) and first.p2p.max() < pair.target.n_vertices


def test_an_isometric_pair_maps_at_least_as_well_as_its_initialization(isometric_pair):
    """Against LAB's own start (ring correspondence and Steklov block only). Not asserted: the Eq. 15
    landmark map in LB at k = 6 is closer on this pair (0.0174 against LAB's 0.0237, nearest-vertex floor
    0.0146); LAB's energy is conformal, not isometric (see results/lab/README.md)."""
    pair, truth = isometric_pair
    result, stage, builder = run_lab(pair)

    def error(p2p):
        return np.linalg.norm(pair.target.vertices[p2p] - truth, axis=1).mean()

    src, tgt = builder.build_pair(pair.source, pair.target, pair.landmarks)
    _, start = stage.initial_maps(pair, src, tgt)
    assert error(result.p2p) < error(start), (error(result.p2p), error(start))
    assert error(result.p2p) < 0.05  # unit area: the shape is about 0.5 across


def test_a_pair_grows_each_radius_until_both_rings_are_long_enough(isometric_pair):
    pair, _ = isometric_pair
    builder = LandmarkAdaptedBasis(radius=0.02, k_steklov=6, k_interior=20, min_ring=14)
    with pytest.raises(LandmarkError, match="raise the radius"):
        builder.build(pair.source, pair.landmarks[:, 0])
    src, tgt = builder.build_pair(pair.source, pair.target, pair.landmarks)
    np.testing.assert_array_equal(src.cut.radius, tgt.cut.radius)
    assert (src.cut.radius > 0.02).all()
    for basis in (src, tgt):
        assert min(len(ring) for ring in basis.cut.rings) >= 14
    smaller = LandmarkAdaptedBasis(radius=0.02, k_steklov=6, k_interior=20, min_ring=8).build_pair(
        pair.source, pair.target, pair.landmarks)[0]
    assert (smaller.cut.radius <= src.cut.radius).all() and (smaller.cut.radius < src.cut.radius).any()


@pytest.mark.parametrize("landmarks, message", [
    ([0, 0, 5], "given 2 times"),
    ([0, 10**6], r"indices span \[0, 1000000\]"),
    ([-1, 3], r"indices span \[-1, 3\]"),
    ([7], "at least 2"),
])
def test_bad_landmarks_are_clear_errors(landmarks, message):
    mesh = bumpy(0)
    with pytest.raises(LandmarkError, match=message):
        LandmarkAdaptedBasis(**SMALL_BASIS).build(mesh, np.array(landmarks))


def test_landmarks_closer_than_the_disk_radius_are_a_clear_error():
    mesh = bumpy(0)
    a = 0
    neighbour = int(mesh.adjacency[a].indices[0])
    with pytest.raises(LandmarkError, match="closer than twice the disk radius"):
        LandmarkAdaptedBasis(**SMALL_BASIS).build(mesh, np.array([a, neighbour]))


def test_a_ring_too_short_for_the_steklov_functions_is_a_clear_error():
    mesh = bumpy(0)
    with pytest.raises(LandmarkError, match="raise the radius"):
        LandmarkAdaptedBasis(radius=0.01, k_steklov=10, k_interior=20, min_ring=12).build(mesh, farthest_points(mesh.vertices, 3, 0))


def test_the_stage_refuses_another_basis(isometric_pair):
    pair, _ = isometric_pair
    lb = LaplaceBeltramiBasis(k=5).compute(pair.source)
    with pytest.raises(ValueError, match="own basis"):
        LandmarkAdaptedMatching()(pair, lb, lb)


def test_bcicp_landmarks_are_the_template_points_of_both_shapes(shared_data):
    """``dataset.landmarks`` on FAUST: rows (A.vts[line], B.vts[line]); a line beyond the template is an error."""
    from elastic_bench.datasets.base import DatasetError
    from elastic_bench.datasets.bcicp import BCICPDataset

    root = shared_data / "faust_5k"
    pair = BCICPDataset(root, landmarks=[0, 4, 1915]).load_pair("tr_reg_000__tr_reg_001")
    vts = [np.loadtxt(root / "vtx_5k" / "corres" / f"{n}.vts", dtype=int) - 1 for n in ("tr_reg_000", "tr_reg_001")]
    np.testing.assert_array_equal(pair.landmarks, np.stack([vts[0][[0, 4, 1915]], vts[1][[0, 4, 1915]]], 1))
    assert BCICPDataset(root).load_pair("tr_reg_000__tr_reg_001").landmarks is None
    with pytest.raises(DatasetError, match="out of range"):
        BCICPDataset(root, landmarks=[0, 10**6]).load_pair("tr_reg_000__tr_reg_001")


def test_the_per_mesh_basis_is_the_landmark_free_limit_and_carries_the_parameters():
    mesh = bumpy(0)
    builder = LandmarkAdaptedBasis(**SMALL_BASIS)
    basis = builder.compute(mesh)
    lb = LaplaceBeltramiBasis(k=builder.k_interior).compute(mesh)
    assert basis.k == builder.k == builder.k_interior and basis.kind == "lab"
    np.testing.assert_allclose(basis.functions, lb.functions)
    assert LandmarkAdaptedMatching().builder(basis) == builder
