"""Normal-transfer rendering: colours, camera, z-buffer, lighting, comparison figure, input checks."""

import matplotlib.image as mpimg
import numpy as np
import pytest

from elastic_bench.viz import render
from elastic_bench.core.mesh import Mesh, load_mesh
from elastic_bench.viz.render import (
    LIGHT_DIRECTION,
    normal_colors,
    rasterize,
    render_comparison,
    render_mesh,
    transfer_colors,
    up_rotation,
    view_rotation,
)
from tests.meshes import box, icosphere

BLACK = (0.0, 0.0, 0.0)


@pytest.fixture(scope="module")
def sphere():
    return icosphere(3)


def _disc(image):
    """Mask, centre (x, y) and radius of the drawn region on a black background."""
    mask = image.any(axis=2)
    rows, cols = np.nonzero(mask)
    return mask, np.array([cols.mean() + 0.5, rows.mean() + 0.5]), np.sqrt(mask.sum() / np.pi)


def _analytic_normals(image, view, up):
    """World normals of the unit sphere seen at each pixel of the disc's inner 85 %."""
    mask, centre, radius = _disc(image)
    rows, cols = np.nonzero(mask)
    u = (cols + 0.5 - centre[0]) / radius
    v = (centre[1] - rows - 0.5) / radius
    inner = u**2 + v**2 < 0.85**2
    camera = np.stack([u, v, np.sqrt(np.clip(1 - u**2 - v**2, 0, 1))], 1)[inner]
    return (rows[inner], cols[inner]), camera, camera @ view_rotation(view, up)


def test_normal_colors_map_directions_to_rgb():
    normals = np.array([[1.0, 0, 0], [0, -2.0, 0], [0, 0, 0.5], [3.0, 4.0, 0]])
    expected = np.array([[1, 0.5, 0.5], [0.5, 0, 0.5], [0.5, 0.5, 1], [0.8, 0.9, 0.5]])
    np.testing.assert_allclose(normal_colors(normals), expected)
    with pytest.raises(ValueError, match=r"\(n, 3\)"):
        normal_colors(np.zeros((4, 2)))
    with pytest.raises(ValueError, match="NaN"):
        normal_colors(np.full((1, 3), np.nan))


def test_transfer_pulls_the_target_colours_back(sphere, rng):
    own = normal_colors(sphere.vertex_normals)
    np.testing.assert_array_equal(transfer_colors(sphere, np.arange(sphere.n_vertices)), own)
    p2p = rng.integers(0, sphere.n_vertices, 50)
    np.testing.assert_array_equal(transfer_colors(sphere, p2p, n_source=50), own[p2p])


@pytest.mark.parametrize(
    "p2p, n_source, message",
    [
        (np.arange(10), 11, r"per source vertex \(11\), got 10 entries"),
        (np.array([0, 1, 642]), None, r"span \[0, 642\] but the target has 642"),
        (np.array([-1, 0]), None, "span"),
        (np.array([0.0, 1.0]), None, "integer"),
        (np.zeros((2, 2), dtype=int), None, "1-d"),
    ],
)
def test_bad_vertex_maps_raise_clear_errors(sphere, p2p, n_source, message):
    with pytest.raises(ValueError, match=message):
        transfer_colors(sphere, p2p, n_source)


def test_up_rotation_is_a_rotation_taking_up_to_z():
    for up in ("x", "y", "z", "-x", "-y", "-z"):
        r = up_rotation(up)
        np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(r) == pytest.approx(1.0)
        axis = np.zeros(3)
        axis["xyz".index(up[-1])] = -1.0 if up.startswith("-") else 1.0
        np.testing.assert_allclose(r @ axis, [0, 0, 1], atol=1e-12)
    # A y-up mesh seen from the front: screen right = x, screen up = y, viewer on +z.
    np.testing.assert_allclose(view_rotation((0, 0), "y"), np.eye(3), atol=1e-12)
    with pytest.raises(ValueError, match="up must be"):
        up_rotation("w")


@pytest.mark.parametrize("view, up", [((0, 0), "z"), ((0, 0), "y"), ((30, -60), "z"), ((-20, 135), "-y")])
def test_sphere_shows_the_normal_facing_each_pixel(sphere, view, up):
    image = render_mesh(sphere, normal_colors(sphere.vertex_normals), view=view, up=up, size=(81, 81), background=BLACK, lighting=0.0)
    assert image.shape == (81, 81, 3) and image.dtype == np.uint8
    pixels, _, world = _analytic_normals(image, view, up)
    np.testing.assert_allclose(image[pixels] / 255.0, (world + 1) / 2, atol=0.03)
    # The centre pixel shows the normal facing the camera; corners are background.
    toward_viewer = view_rotation(view, up)[2]
    np.testing.assert_allclose(image[40, 40] / 255.0, (toward_viewer + 1) / 2, atol=0.02)
    assert (image[[0, 0, -1, -1], [0, -1, 0, -1]] == 0).all()


def test_y_up_mesh_has_its_top_at_the_top_of_the_image(sphere):
    colors = np.where(sphere.vertices[:, [1]] > 0.5, [1.0, 0, 0], [0, 0, 1.0])  # red cap on +y
    image = render_mesh(sphere, colors, up="y", size=(60, 60), lighting=0.0, background=BLACK)
    mask, centre, _ = _disc(image)
    red_rows = np.nonzero(image[..., 0] > 200)[0]
    assert red_rows.size and red_rows.max() < centre[1]


def test_a_rotation_matrix_view_equals_the_angles(sphere):
    colors = normal_colors(sphere.vertex_normals)
    by_angles = render_mesh(sphere, colors, view=(25, 40), up="y", size=(50, 40))
    by_matrix = render_mesh(sphere, colors, view=view_rotation((25, 40), "y"), size=(50, 40))
    np.testing.assert_array_equal(by_angles, by_matrix)
    assert by_angles.shape == (40, 50, 3)
    with pytest.raises(ValueError, match="rotation"):
        render_mesh(sphere, colors, view=2 * np.eye(3))
    with pytest.raises(ValueError, match="elev, azim"):
        render_mesh(sphere, colors, view=(1, 2, 3))


@pytest.mark.parametrize("near_first", [True, False])
def test_zbuffer_keeps_the_nearer_triangle(near_first):
    points = np.array([[0, 0], [20, 0], [0, 20], [4, 4], [12, 4], [4, 12]], dtype=float)
    depth = np.array([0.0, 0.0, 0.0, 1.0, 1.0, 1.0])  # the small triangle is nearer
    faces = np.array([[0, 1, 2], [3, 4, 5]])
    if near_first:
        faces = faces[::-1]
    near = 0 if near_first else 1
    face_id, weights = rasterize(points, depth, faces, (20, 20))
    assert face_id[6, 6] == near  # inside both
    assert face_id[1, 15] == 1 - near  # only in the large one
    assert face_id[19, 19] == -1  # in neither
    np.testing.assert_allclose(weights[face_id >= 0].sum(1), 1.0)
    p = np.array([6.5, 6.5])  # pixel (6, 6) centre, barycentric in the small triangle
    np.testing.assert_allclose(weights[6, 6] @ points[faces[near]], p)


@pytest.mark.parametrize("budget", [None, 8])
def test_exact_depth_ties_go_to_the_lowest_face_id(budget, monkeypatch):
    if budget:
        monkeypatch.setattr(render, "_CANDIDATE_BUDGET", budget)  # the two copies land in different chunks
    points = np.array([[0, 0], [10, 0], [0, 10]], dtype=float)
    face_id, _ = rasterize(points, np.zeros(3), np.array([[0, 1, 2], [1, 2, 0]]), (10, 10))
    assert set(np.unique(face_id)) == {-1, 0}


def test_chunked_rasterization_matches_a_single_pass(sphere, monkeypatch):
    camera = sphere.vertices @ view_rotation((10, 20)).T
    points = (camera[:, :2] + 1.1) * 20
    one_pass = rasterize(points, camera[:, 2], sphere.faces, (44, 44))
    monkeypatch.setattr(render, "_CANDIDATE_BUDGET", 64)  # front and back faces now fall in different chunks
    chunked = rasterize(points, camera[:, 2], sphere.faces, (44, 44))
    np.testing.assert_array_equal(chunked[0], one_pass[0])
    np.testing.assert_allclose(chunked[1], one_pass[1])
    front = sphere.face_normals @ view_rotation((10, 20))[2] > 0
    assert front[chunked[0][chunked[0] >= 0]].all()


def test_render_occludes_the_farther_of_two_triangles():
    # Two parallel triangles in x = const planes; the camera (view (0, 0), z up) sits on +x.
    tri = np.array([[0, -1, -1], [0, 1, -1], [0, 0, 1]], dtype=float)
    vertices = np.concatenate([tri + [1.0, 0, 0], tri * [1, 0.5, 0.5] + [2.0, 0, 0]])
    mesh = Mesh(vertices, [[0, 1, 2], [3, 4, 5]], "two triangles")
    colors = np.repeat([[1.0, 0, 0], [0, 0, 1.0]], 3, axis=0)  # far red, near blue
    image = render_mesh(mesh, colors, size=(41, 41), lighting=0.0, antialias=1)
    np.testing.assert_array_equal(image[21, 20], [0, 0, 255])
    np.testing.assert_array_equal(image[37, 6], [255, 0, 0])


def test_lighting_is_two_sided_lambert(sphere):
    colors = np.full((sphere.n_vertices, 3), 0.8)
    plain = render_mesh(sphere, colors, size=(81, 81), lighting=0.0, background=BLACK)
    lit = render_mesh(sphere, colors, size=(81, 81), lighting=0.6, background=BLACK)
    pixels, camera, _ = _analytic_normals(plain, (0, 0), "z")
    expected = 0.8 * (0.4 + 0.6 * np.abs(camera @ LIGHT_DIRECTION))
    np.testing.assert_allclose(lit[pixels][:, 0] / 255.0, expected, atol=0.03)
    inside_out = Mesh(sphere.vertices, sphere.faces[:, ::-1], "inverted sphere")  # normals point inwards
    np.testing.assert_array_equal(render_mesh(inside_out, colors, size=(81, 81), lighting=0.6, background=BLACK), lit)
    flat = render_mesh(box(0), np.full((8, 3), 0.8), view=(20, 30), size=(60, 60), lighting=0.6, shading="flat", antialias=1)
    assert len(np.unique(flat.reshape(-1, 3), axis=0)) == 4  # background and three visible faces


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"vertex_colors": np.zeros((5, 3))}, "vertex_colors must have shape"),
        ({"vertex_colors": np.full((642, 3), 2.0)}, r"in \[0, 1\]"),
        ({"size": (0, 10)}, "size"),
        ({"lighting": 1.5}, "lighting"),
        ({"shading": "phong"}, "shading"),
    ],
)
def test_render_rejects_bad_arguments(sphere, kwargs, message):
    arguments = {"vertex_colors": normal_colors(sphere.vertex_normals)} | kwargs
    with pytest.raises(ValueError, match=message):
        render_mesh(sphere, **arguments)


def test_comparison_writes_one_labelled_png(sphere, tmp_path, rng):
    maps = {"identity": np.arange(sphere.n_vertices), "random": rng.integers(0, sphere.n_vertices, sphere.n_vertices)}
    views = [(0, 0), view_rotation((30, 90))]  # angles and a rotation may be mixed
    path = render_comparison(sphere, sphere, maps, tmp_path / "cmp.png", views=views, height=80, title="t")
    image = mpimg.imread(path)
    assert image.shape[0] > 2 * 80 and image.shape[1] > 3 * 80  # two rows, three columns
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cmp.png"]
    single = mpimg.imread(render_comparison(sphere, sphere, maps, tmp_path / "one.png", views=(10, 20), height=80))
    assert 80 < single.shape[0] < 2 * 80


def test_comparison_checks_every_map_before_writing(sphere, tmp_path):
    good = np.arange(sphere.n_vertices)
    with pytest.raises(ValueError, match="per source vertex"):
        render_comparison(sphere, sphere, {"ok": good, "short": good[:-1]}, tmp_path / "x.png")
    with pytest.raises(ValueError, match="no maps"):
        render_comparison(sphere, sphere, {}, tmp_path / "x.png")
    with pytest.raises(ValueError, match="PNG"):
        render_comparison(sphere, sphere, {"ok": good}, tmp_path / "x.jpg")
    assert not any(tmp_path.iterdir())


@pytest.mark.realdata
def test_homer_ground_truth_transfer_resembles_the_source_normals(shared_data, tmp_path):
    folder = shared_data / "caricature"
    source, target = load_mesh(folder / "homerA.obj"), load_mesh(folder / "homerB.obj")
    gt = np.loadtxt(folder / "gt_homerA_homerB.txt").astype(int)
    transferred = 2 * transfer_colors(target, gt, source.n_vertices) - 1
    # Same pose and orientation: pulled-back normals mostly agree with the source's own.
    assert np.median(np.einsum("ij,ij->i", transferred, source.vertex_normals)) > 0.9
    path = render_comparison(target, source, {"ground truth": gt}, tmp_path / "homer.png", up="y", height=120)
    image = mpimg.imread(path)
    assert image.shape[0] > 120 and image.shape[1] < image.shape[0] * 2  # tall panels, not square ones
