"""Mesh loading, validation errors and cached geometry."""

import warnings

import numpy as np
import pytest

from elastic_bench.core.mesh import Mesh, MeshError, MeshWarning, load_mesh
from tests.meshes import box, icosphere, open_grid


def write_off(path, vertices, faces):
    lines = ["OFF", f"{len(vertices)} {len(faces)} 0"]
    lines += [" ".join(map(repr, map(float, v))) for v in vertices]
    lines += ["3 " + " ".join(map(str, f)) for f in faces]
    path.write_text("\n".join(lines) + "\n")
    return path


TETRA_V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
TETRA_F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])


def test_load_keeps_vertex_order_and_normalizes(tmp_path):
    order = np.array([3, 1, 0, 2])
    path = write_off(tmp_path / "t.off", TETRA_V[order], np.argsort(order)[TETRA_F])
    raw = load_mesh(path, normalize=False)
    np.testing.assert_allclose(raw.vertices, TETRA_V[order])
    unit = load_mesh(path)
    assert unit.total_area == pytest.approx(1.0)
    np.testing.assert_allclose(unit.vertices / np.linalg.norm(unit.vertices[1] - unit.vertices[2]),
                               (raw.vertices - raw.vertices.mean(0)) / np.linalg.norm(raw.vertices[1] - raw.vertices[2]), atol=0.3)


@pytest.mark.parametrize(
    "vertices, faces, message",
    [
        (np.vstack([TETRA_V[:3], [[np.nan, 0, 0]]]), TETRA_F, "NaN or infinite"),
        (TETRA_V, np.vstack([TETRA_F[:3], [[1, 2, 7]]]), "face ind.*(must lie|outside the range)"),
        (TETRA_V, np.vstack([TETRA_F, [[1, 1, 2]]]), "repeat a vertex"),
        (np.vstack([TETRA_V, [[2, 0, 0]], [[3, 0, 0]]]), np.vstack([TETRA_F, [[1, 4, 5]]]), "zero area"),
        (np.vstack([TETRA_V, [[5, 5, 5]]]), TETRA_F, "not referenced"),
    ],
)
def test_bad_meshes_raise_named_errors(tmp_path, vertices, faces, message):
    path = write_off(tmp_path / "bad.off", vertices, faces)
    with pytest.raises(MeshError, match=message) as info:
        load_mesh(path)
    assert "bad.off" in str(info.value)


def test_non_manifold_edge_raises():
    v = np.vstack([TETRA_V, [[1, 1, -1]]])
    f = np.vstack([TETRA_F, [[0, 1, 4]]])  # third face on edge (0, 1)
    with pytest.raises(MeshError, match="non-manifold edges"):
        Mesh(v, f, "fin").validate()


def test_missing_file_and_format(tmp_path):
    with pytest.raises(FileNotFoundError, match="nope.off"):
        load_mesh(tmp_path / "nope.off")
    (tmp_path / "m.xyz").write_text("1 2 3\n")
    with pytest.raises(MeshError, match="unsupported mesh format"):
        load_mesh(tmp_path / "m.xyz")


@pytest.mark.parametrize("header", [b"", b"OFF\n4 4 0\n"])
def test_binary_garbage_in_an_off_file_names_the_file(tmp_path, header):
    from elastic_bench.datasets.base import vertex_count

    path = tmp_path / "garbage.off"
    path.write_bytes(header + bytes(np.random.default_rng(0).integers(128, 256, 4000, dtype=np.uint8)))
    for read in (vertex_count, load_mesh):  # the dataset's header check, then the loader
        with pytest.raises(MeshError, match=r"garbage\.off: (not a text OFF file|could not be read)") as info:
            read(path)
        assert "\n" not in str(info.value)


def test_components_and_pinched_vertices_warn():
    s = icosphere(1)
    two = Mesh(np.vstack([s.vertices, s.vertices + 3]), np.vstack([s.faces, s.faces + s.n_vertices]), "two")
    with pytest.warns(MeshWarning, match="2 connected components"):
        two.validate()
    # Two tetrahedra sharing one vertex: a pinched vertex, still usable.
    v = np.vstack([TETRA_V, TETRA_V[1:] * -1])
    f = np.vstack([TETRA_F, np.where(TETRA_F == 0, 0, TETRA_F + 3)[:, ::-1]])
    pinched = Mesh(v, f, "bowtie")
    assert pinched.pinched_vertices.tolist() == [0]
    with pytest.warns(MeshWarning, match="pinched"):
        pinched.validate()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        icosphere(2).validate()
        assert icosphere(2).pinched_vertices.size == 0 and open_grid().pinched_vertices.size == 0


@pytest.mark.parametrize("mesh", [icosphere(2), box(1), open_grid()], ids=lambda m: m.name)
def test_mass_and_areas(mesh):
    for kind in ("voronoi", "barycentric"):
        m = mesh.mass(kind)
        assert m.shape == (mesh.n_vertices,) and (m > 0).all()
        assert m.sum() == pytest.approx(mesh.total_area)
    with pytest.raises(ValueError, match="unknown mass kind"):
        mesh.mass("lumped")


def test_voronoi_mass_of_regular_grid_is_cell_area():
    grid = open_grid(6, 6)
    g = Mesh(grid.vertices * [1, 1, 0], grid.faces, "flat grid")
    h = 1 / 5
    interior = g.mass("voronoi").reshape(6, 6)[1:-1, 1:-1]
    np.testing.assert_allclose(interior, h * h)


def test_normals_point_outward_on_sphere():
    s = icosphere(2)
    radial = s.vertices / np.linalg.norm(s.vertices, axis=1, keepdims=True)
    assert np.einsum("ij,ij->i", s.vertex_normals, radial).min() > 0.99
    np.testing.assert_allclose(np.linalg.norm(s.vertex_normals, axis=1), 1.0)


def test_edges_and_flaps():
    s = icosphere(1)
    assert len(s.edges) == 3 * s.n_faces // 2
    assert (s.edge_face_counts == 2).all() and s.boundary_edges.size == 0
    fl = s.edge_flaps
    assert len(fl.edges) == len(s.edges)
    for e in range(0, len(fl.edges), 7):
        i, j = fl.edges[e]
        f0, f1 = s.faces[fl.faces[e]]
        assert {i, j, fl.opposite[e, 0]} == set(f0) and {i, j, fl.opposite[e, 1]} == set(f1)
        pos = list(f0).index(i)
        assert f0[(pos + 1) % 3] == j  # oriented as in the first face
    g = open_grid(4, 3)
    assert len(g.boundary_edges) == 2 * (3 + 2) and len(g.edge_flaps.edges) == len(g.edges) - len(g.boundary_edges)


@pytest.mark.realdata
@pytest.mark.slow
def test_every_shared_mesh_loads(shared_data):
    paths = sorted(p for p in shared_data.rglob("*") if p.suffix in (".off", ".obj"))
    assert len(paths) > 200
    for path in paths[:: max(1, len(paths) // 40)] + [p for p in paths if "scape" in str(p)][:1]:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", MeshWarning)
            mesh = load_mesh(path)
        assert mesh.total_area == pytest.approx(1.0) and mesh.n_vertices > 1000


@pytest.mark.realdata
def test_scape_pinched_vertex_warns_but_loads(shared_data):
    with pytest.warns(MeshWarning, match="1 pinched"):
        mesh = load_mesh(shared_data / "scape" / "Meshes" / "mesh000.off")
    assert mesh.n_vertices == 12500
