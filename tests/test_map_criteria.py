"""Ground-truth-free criteria of a vertex map on small meshes where the answer is known in closed form:
the identity, a similarity, a one-axis stretch, a collapse onto one vertex, a random permutation."""

import numpy as np
import pytest

from elastic_bench.core.mesh import Mesh
from elastic_bench.evaluation.point_descriptors import curvature_descriptor, mean_curvature
from elastic_bench.evaluation.map_criteria import (CriterionError, area_distortion, conformal_distortion,
                                                    descriptor_residual, dirichlet_ratio, landmark_residual)
from elastic_bench.evaluation.residuals import coverage
from meshes import icosphere, open_grid


@pytest.fixture(scope="module")
def sphere():
    return icosphere(2)


def descriptors(mesh: Mesh) -> np.ndarray:
    """A smooth per-vertex descriptor: a few functions of the coordinates."""
    x = mesh.vertices
    return np.column_stack([x, x ** 2, np.sin(3 * x)])


def test_identity_on_the_same_mesh(sphere):
    same = np.arange(sphere.n_vertices)
    assert coverage(same, sphere.mass()) == pytest.approx(1.0)
    assert dirichlet_ratio(sphere, sphere, same) == pytest.approx(1.0)
    assert descriptor_residual(descriptors(sphere), descriptors(sphere), same, sphere.mass()) == pytest.approx(0.0, abs=1e-12)
    assert area_distortion(sphere, sphere, same) == pytest.approx(0.0, abs=1e-9)
    assert conformal_distortion(sphere, sphere, same) == pytest.approx(0.0, abs=1e-6)


def test_a_similarity_scales_area_and_energy_but_keeps_angles(sphere):
    """Target = source rotated and scaled by s: area ratio s^2 on every face, Dirichlet ratio s^2, conformal."""
    s, angle = 1.5, 0.7
    rotation = np.array([[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]])
    target = Mesh(s * sphere.vertices @ rotation.T, sphere.faces)
    same = np.arange(sphere.n_vertices)
    assert dirichlet_ratio(sphere, target, same) == pytest.approx(s ** 2)
    assert area_distortion(sphere, target, same) == pytest.approx(np.log(s ** 2))
    assert conformal_distortion(sphere, target, same) == pytest.approx(0.0, abs=1e-6)


def test_a_stretch_has_the_closed_form_area_and_conformal_distortion():
    """A flat grid stretched by 2 along x: singular values 2 and 1 on every face, area ratio 2,
    MIPS energy (4 + 1) / (2 * 2)."""
    flat = open_grid(6, 5, bump=0.0)
    flat = Mesh(flat.vertices * np.array([1, 1, 0]), flat.faces)
    stretched = Mesh(flat.vertices * np.array([2.0, 1.0, 0.0]), flat.faces)
    same = np.arange(flat.n_vertices)
    assert area_distortion(flat, stretched, same) == pytest.approx(np.log(2.0))
    assert conformal_distortion(flat, stretched, same) == pytest.approx(np.log(1.25))


def test_a_collapse_covers_little_and_every_face_is_degenerate(sphere):
    collapsed = np.zeros(sphere.n_vertices, dtype=int)
    assert coverage(collapsed, sphere.mass()) == pytest.approx(sphere.mass()[0] / sphere.mass().sum())
    assert coverage(collapsed, sphere.mass()) < 0.01
    assert dirichlet_ratio(sphere, sphere, collapsed) == pytest.approx(0.0)  # why it is read beside coverage
    assert area_distortion(sphere, sphere, collapsed, cap=5.0) == pytest.approx(5.0)
    assert conformal_distortion(sphere, sphere, collapsed, cap=3.0) == pytest.approx(3.0)


def test_a_random_permutation_is_rough_and_loses_the_descriptors(sphere):
    shuffled = np.random.default_rng(1).permutation(sphere.n_vertices)
    assert coverage(shuffled, sphere.mass()) == pytest.approx(1.0)  # a bijection covers everything
    assert dirichlet_ratio(sphere, sphere, shuffled) > 10.0
    residual = descriptor_residual(descriptors(sphere), descriptors(sphere), shuffled, sphere.mass())
    assert 0.7 < residual < 1.3  # about the random-pair scale
    assert area_distortion(sphere, sphere, shuffled) > 1.0
    # a small perturbation of the identity stays close to it
    near = np.arange(sphere.n_vertices)
    near[:5] = near[5:10]
    assert dirichlet_ratio(sphere, sphere, near) < dirichlet_ratio(sphere, sphere, shuffled)
    assert descriptor_residual(descriptors(sphere), descriptors(sphere), near, sphere.mass()) < 0.1


@pytest.mark.parametrize("p2p, message", [
    (np.zeros(3, dtype=int), r"expected \(162,\)"),
    (np.zeros(162), "integer vertex ids"),
    (np.full(162, 162), r"must lie in \[0, 162\)"),
    (-np.ones(162, dtype=int), r"must lie in \[0, 162\)"),
])
def test_bad_vertex_maps_give_one_line_errors(sphere, p2p, message):
    for criterion in (dirichlet_ratio, area_distortion, conformal_distortion):
        with pytest.raises(CriterionError, match=message) as info:
            criterion(sphere, sphere, p2p)
        assert "\n" not in str(info.value)
    with pytest.raises(CriterionError, match=message):
        descriptor_residual(descriptors(sphere), descriptors(sphere), p2p, sphere.mass())


def test_bad_descriptors_give_one_line_errors(sphere):
    f = descriptors(sphere)
    same = np.arange(sphere.n_vertices)
    with pytest.raises(CriterionError, match="descriptors must be"):
        descriptor_residual(f, f[:, :3], same, sphere.mass())
    with pytest.raises(CriterionError, match="source mass has shape"):
        descriptor_residual(f, f, same, sphere.mass()[:10])


def test_mean_curvature_of_a_sphere_and_a_plane():
    sphere = icosphere(3)
    radius = np.linalg.norm(sphere.vertices, axis=1).mean()
    assert mean_curvature(sphere) == pytest.approx(np.full(sphere.n_vertices, 1.0 / radius), rel=1e-3)
    doubled = Mesh(2.0 * sphere.vertices, sphere.faces)
    assert mean_curvature(doubled) == pytest.approx(mean_curvature(sphere) / 2.0, rel=1e-9)
    flat = open_grid(6, 5, bump=0.0)
    flat = Mesh(flat.vertices * np.array([1, 1, 0]), flat.faces)
    assert np.abs(mean_curvature(flat)).max() < 1e-9
    smoothed = curvature_descriptor(sphere, times=(1e-3, 1e-2))
    assert smoothed.shape == (sphere.n_vertices, 2)
    assert smoothed == pytest.approx(1.0 / radius, rel=1e-3)  # heat keeps a constant
    with pytest.raises(ValueError, match="non-negative"):
        curvature_descriptor(sphere, times=(-1.0,))


def test_landmark_residual(sphere):
    same = np.arange(sphere.n_vertices)
    landmarks = np.array([[0, 0], [10, 10], [50, 50]])
    assert landmark_residual(sphere, same, landmarks) == 0.0
    moved = same.copy()
    moved[10] = 11
    expected = np.linalg.norm(sphere.vertices[11] - sphere.vertices[10]) / 3
    assert landmark_residual(sphere, moved, landmarks) == pytest.approx(expected)
    with pytest.raises(CriterionError, match=r"\(L, 2\)"):
        landmark_residual(sphere, same, np.array([1, 2, 3]))
    with pytest.raises(CriterionError, match="out of range"):
        landmark_residual(sphere, same, np.array([[0, 500]]))
