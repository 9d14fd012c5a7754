"""Reversible Harmonic Maps (elastic_bench/methods/rhm/): the geodesic embedding, the precise projection it
uses, the energy and residual over the iterations, an isometric pair, determinism and clear errors."""

import numpy as np
import pytest

from elastic_bench.bases.laplace import cotan_laplacian
from elastic_bench.core.correspondence import Correspondence, PairInputs
from elastic_bench.evaluation.geodesics import HeatGeodesics
from elastic_bench.core.mesh import Mesh
from elastic_bench.core.precise import project_to_nearby_triangles, project_to_triangles
from elastic_bench.methods.rhm.energy import PointMap, RHMError, RHMSettings, Surface, reverse_vertex_map, reversible_harmonic_maps
from elastic_bench.methods.rhm.embedding import GeodesicEmbedding, classical_mds, smacof, stress
from elastic_bench.methods.rhm.method import ReversibleHarmonicMaps
from tests.test_smooth_shells import bumpy, rotated

EMBED = GeodesicEmbedding(dimension=8, samples=120, smacof_iterations=30)
FAST = dict(samples=120, smacof_iterations=30, iterations_max=40, iterations_min=10, growth=20)


def permuted(mesh: Mesh, seed: int = 1):
    """A rigidly moved copy with shuffled vertex order, and the map mesh -> copy (exact ground truth)."""
    order = np.random.default_rng(seed).permutation(mesh.n_vertices)  # copy vertex i is mesh vertex order[i]
    inverse = np.argsort(order)
    moved = rotated(mesh)
    return Mesh(moved.vertices[order], inverse[mesh.faces], "copy"), inverse


def noisy(truth: np.ndarray, mesh: Mesh, share: float, seed: int = 2) -> np.ndarray:
    """``truth`` with a ``share`` of the vertices sent two edges away (a random walk on the copy)."""
    rng = np.random.default_rng(seed)
    adjacency = mesh.adjacency.tocsr()
    p2p = truth.copy()
    for v in np.flatnonzero(rng.random(len(p2p)) < share):
        for _ in range(2):
            neighbours = adjacency.indices[adjacency.indptr[p2p[v]]:adjacency.indptr[p2p[v] + 1]]
            p2p[v] = neighbours[rng.integers(len(neighbours))]
    return p2p


def surface(mesh: Mesh) -> Surface:
    return Surface(EMBED(mesh), cotan_laplacian(mesh), mesh.mass("voronoi"), mesh.faces)


@pytest.fixture(scope="module")
def pair():
    source = bumpy(0)
    target, truth = permuted(source)
    return source, target, truth, surface(source), surface(target)


def test_embedding_distances_follow_geodesics_and_smacof_lowers_the_stress():
    mesh = bumpy(0)
    samples = EMBED.sample(mesh)
    distances = EMBED.sample_distances(mesh, samples)
    start = classical_mds(distances, 8)
    refined = smacof(start, distances, 30)
    assert stress(refined, distances) < stress(start, distances)
    x = EMBED(mesh)
    np.testing.assert_allclose(x[samples], refined, atol=1e-12)  # the samples keep their MDS positions
    sources = np.array([0, 100, 400])
    geodesic = HeatGeodesics().distances(mesh, sources)
    euclid = np.linalg.norm(x[None, :, :] - x[sources][:, None, :], axis=2)
    far = geodesic > 0.2 * geodesic.max()
    assert np.median(np.abs(euclid[far] - geodesic[far]) / geodesic[far]) < 0.1


def test_nearby_projection_equals_the_exhaustive_one_near_the_surface_and_never_moves_away(rng):
    mesh = bumpy(1)
    x = EMBED(mesh)
    queries = x[rng.permutation(mesh.n_vertices)] + 0.002 * rng.standard_normal(x.shape)
    exact_face, exact_bary = project_to_triangles(queries, x, mesh.faces)
    face, bary = project_to_nearby_triangles(queries, x, mesh.faces, 4)
    assert np.mean(face == exact_face) > 0.99
    far = rng.standard_normal(x.shape)  # queries far away: the current face is kept when it is closer
    current = project_to_triangles(far, x, mesh.faces)[0]
    face, bary = project_to_nearby_triangles(far, x, mesh.faces, 1, current)
    def distance(f, b):
        return np.linalg.norm(far - np.einsum("nc,ncd->nd", b, x[mesh.faces[f]]), axis=1)
    current_bary = project_to_triangles(far, x, mesh.faces)[1]
    assert np.all(distance(face, bary) <= distance(current, current_bary) + 1e-12)


def test_energy_never_grows_at_fixed_beta_and_the_residual_shrinks(pair):
    source, target, truth, s1, s2 = pair
    start = noisy(truth, target, 0.5)
    settings = RHMSettings(growth=1, iterations_max=15, iterations_min=15)
    _, _, history = reversible_harmonic_maps(s1, s2, start, reverse_vertex_map(start, s2.embedding), settings)
    totals = [history[0]["total"]]
    for record in history[1:]:
        totals += [record["half"], record["total"]]
    assert np.all(np.diff(totals) <= 1e-12 * totals[0])
    assert totals[-1] < 0.5 * totals[0]
    grown = RHMSettings(growth=10, iterations_max=30, iterations_min=30)
    _, _, history = reversible_harmonic_maps(s1, s2, start, reverse_vertex_map(start, s2.embedding), grown)
    residuals = [r["residual"] for r in history]
    assert residuals[-1] < 0.5 * residuals[0]
    assert [r["beta"] for r in history[1:]][:12] == pytest.approx([5e-3 * min(i, 10) for i in range(1, 13)])


@pytest.mark.parametrize("projection", ["precise", "vertex"])
def test_an_isometric_pair_is_mapped_at_least_as_well_as_its_start(pair, projection):
    source, target, truth, *_ = pair
    start = noisy(truth, target, 0.5)
    stage = ReversibleHarmonicMaps(**FAST, projection=projection)
    result = stage(Correspondence(start), None, None, pair=PairInputs("copy", source, target))
    def error(p2p):
        return np.linalg.norm(target.vertices[p2p] - target.vertices[truth], axis=1).mean()
    assert error(result.p2p) <= error(start)
    assert error(result.p2p) < 0.8 * error(start)  # and better: the noise is smoothed out
    assert result.history[-1]["iterations"] >= FAST["iterations_min"]


def test_rhm_is_deterministic(pair):
    source, target, truth, *_ = pair
    start = noisy(truth, target, 0.3)
    inputs = PairInputs("copy", source, target, landmarks=np.array([[0, truth[0]], [50, truth[50]]]))
    runs = [ReversibleHarmonicMaps(**FAST)(Correspondence(start), None, None, pair=inputs) for _ in range(2)]
    np.testing.assert_array_equal(runs[0].p2p, runs[1].p2p)
    assert runs[0].p2p[0] == truth[0] and runs[0].p2p[50] == truth[50]  # pinned landmarks stay
    np.testing.assert_array_equal(runs[0].history[-1]["energy"], runs[1].history[-1]["energy"])


def test_bad_input_is_a_clear_error_before_any_work(pair):
    source, target, truth, *_ = pair
    stage = ReversibleHarmonicMaps(**FAST)
    start = Correspondence(truth)
    def run(landmarks=None, p2p=truth):
        return stage(Correspondence(p2p), None, None, pair=PairInputs("copy", source, target, landmarks=landmarks))
    with pytest.raises(RHMError, match="source landmarks: index 3 is given 2 times"):
        run(np.array([[3, 1], [3, 2]]))
    with pytest.raises(RHMError, match="target landmarks: index 7 is given 2 times"):
        run(np.array([[3, 7], [4, 7]]))
    with pytest.raises(RHMError, match=r"target landmarks: indices span \[7, 9999\] but the target has 642"):
        run(np.array([[3, 7], [4, 9999]]))
    with pytest.raises(RHMError, match=r"start map: expected one target vertex per source vertex \(642\), got 641"):
        run(p2p=truth[:-1])
    with pytest.raises(RHMError, match=r"start map: indices span \[0, 642\] but the target has 642"):
        run(p2p=np.r_[truth[:-1], 642])
    with pytest.raises(RHMError, match="needs the pair's meshes"):
        stage(start, None, None)
    with pytest.raises(RHMError, match="0 < alpha < 1"):
        ReversibleHarmonicMaps(alpha=1.5)
    with pytest.raises(RHMError, match="projection must be"):
        ReversibleHarmonicMaps(projection="nearest")


def test_a_vertex_map_round_trips_through_point_maps(pair):
    source, target, truth, *_ = pair
    point_map = PointMap.from_vertices(truth, target.faces, target.n_vertices)
    np.testing.assert_array_equal(point_map.vertices(), truth)
    np.testing.assert_allclose(point_map.matrix @ target.vertices, target.vertices[truth])
