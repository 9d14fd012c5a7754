import warnings

import numpy as np
import pytest

from elastic_bench.datasets import DatasetError, SyntheticDataset
from elastic_bench.datasets.synthetic import fibonacci_sphere, retriangulated_points


def dihedral_degrees(mesh) -> np.ndarray:
    """Per interior edge (in ``mesh.edge_flaps`` order): the angle between its two face normals."""
    n = mesh.face_normals[mesh.edge_flaps.faces]
    return np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", n[:, 0], n[:, 1]), -1, 1)))


def max_dihedral_degrees(mesh) -> float:
    return float(dihedral_degrees(mesh).max())


@pytest.fixture(scope="module")
def pairs():
    return [SyntheticDataset().load_pair(name) for name in SyntheticDataset().pair_names()]


def test_default_pairs_are_small_valid_and_retriangulated(pairs):
    assert len(pairs) == 2
    for pair in pairs:
        for mesh in (pair.source, pair.target):
            with warnings.catch_warnings():
                warnings.simplefilter("error")  # no component or pinched-vertex warning
                mesh.validate()
            assert 500 <= mesh.n_vertices <= 1500 and mesh.total_area == pytest.approx(1.0)
            assert mesh.boundary_edges.size == 0
        assert pair.source.n_vertices != pair.target.n_vertices
        assert pair.ground_truth.validate(pair.source, pair.target) is pair.ground_truth
        np.testing.assert_array_equal(pair.landmarks[:, 1], pair.ground_truth.target_points[
            np.searchsorted(pair.ground_truth.source_points, pair.landmarks[:, 0])])


def test_seeded_and_deterministic(pairs):
    again = SyntheticDataset().load_pair("pair00")
    np.testing.assert_array_equal(again.source.vertices, pairs[0].source.vertices)
    np.testing.assert_array_equal(again.target.faces, pairs[0].target.faces)
    other_seed = SyntheticDataset(seed=1).load_pair("pair00")
    assert not np.allclose(other_seed.source.vertices, pairs[0].source.vertices)
    assert not np.allclose(pairs[1].source.vertices, pairs[0].source.vertices)


def test_non_isometric_with_creases(pairs):
    for pair in pairs:
        gt = pair.ground_truth
        k = np.arange(0, len(gt), 7)
        d_source = np.linalg.norm(pair.source.vertices[gt.source_points[k, None]] - pair.source.vertices[gt.source_points[None, k]], axis=-1)
        d_target = np.linalg.norm(pair.target.vertices[gt.target_points[k, None]] - pair.target.vertices[gt.target_points[None, k]], axis=-1)
        far = d_source > 0.2
        distortion = np.median(np.abs(d_target[far] / d_source[far] - 1))
        print(f"{pair.name}: median relative change of distances between gt points {distortion:.3f}, "
              f"max dihedral {max_dihedral_degrees(pair.source):.0f} / {max_dihedral_degrees(pair.target):.0f} deg")
        assert distortion > 0.05
        assert max_dihedral_degrees(pair.source) > 30 and max_dihedral_degrees(pair.target) > 30


def test_ground_truth_is_exact_by_construction(rng):
    source = fibonacci_sphere(500)
    target, shared = retriangulated_points(source, 700, 0.5, rng)
    np.testing.assert_array_equal(target[: shared.size], source[shared])  # shared points are identical
    assert shared.size == 250 and target.shape[0] != source.shape[0]
    # Equal cut heights: both meshes sample the same surface, so gt pairs coincide (up to the
    # per-mesh centring and area normalization), far below the edge length of ~0.07.
    same = SyntheticDataset(n_pairs=1, kind="cut_spheres", cut_heights=(0.3, 0.3)).load_pair("pair00")
    gt = same.ground_truth
    gap = np.linalg.norm(same.source.vertices[gt.source_points] - same.target.vertices[gt.target_points], axis=1)
    assert gap.max() < 0.01


def test_cut_spheres_have_a_crease_of_the_expected_angle():
    pair = SyntheticDataset(n_pairs=1, kind="cut_spheres", cut_heights=(0.6, 0.1)).load_pair("pair00")
    # the rim of a cut at height h meets the sphere at angle arccos(h): 53 and 84 degrees
    assert 40 < max_dihedral_degrees(pair.source) < 65 and 70 < max_dihedral_degrees(pair.target) < 95
    assert pair.source.n_components == 1


def test_cut_spheres_carry_their_creases_as_corresponding_sets(pairs):
    pair = SyntheticDataset(n_pairs=1, kind="cut_spheres", cut_heights=(0.6, 0.1)).load_pair("pair00")
    creases = pair.corresponding_sets["creases"]
    for mesh, vertices in ((pair.source, creases.source_vertices), (pair.target, creases.target_vertices)):
        sharp = mesh.edge_flaps.edges[dihedral_degrees(mesh) > 20]  # every sharp edge lies on the rim
        assert sharp.size and np.isin(sharp, vertices).all()
        assert vertices.size < 0.15 * mesh.n_vertices  # a band along the rim, not a region
    assert all(not p.corresponding_sets for p in pairs)  # kind="features" has none


def test_bad_parameters_are_rejected():
    with pytest.raises(DatasetError, match="kind"):
        SyntheticDataset(kind="blobs")
    with pytest.raises(DatasetError, match="vertices"):
        SyntheticDataset(source_vertices=10)
    with pytest.raises(DatasetError, match="shared_fraction"):
        SyntheticDataset(shared_fraction=0)
    with pytest.raises(DatasetError, match="no pair"):
        SyntheticDataset().load_pair("pair07")
