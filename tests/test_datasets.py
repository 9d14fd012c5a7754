import numpy as np
import pytest

from elastic_bench.core.correspondence import PairInputs
from elastic_bench.datasets import (
    BCICPDataset,
    CaricatureDataset,
    CatLionDataset,
    DatasetError,
    FaustRegistrationsDataset,
    FolderDataset,
    SCAPEDataset,
    SHREC07Dataset,
)
from elastic_bench.datasets.base import check_range, read_indices, symmetry_permutation, vertex_count
from elastic_bench.evaluation.evaluate import point_errors
from elastic_bench.evaluation.scores import symmetric_aware
from elastic_bench.evaluation.geodesics import HeatGeodesics, pair_distances
from elastic_bench.core.ground_truth import GroundTruthError
from elastic_bench.core.mesh import load_mesh
from tests.meshes import icosphere


def write_off(path, mesh):
    lines = ["OFF", f"{mesh.n_vertices} {mesh.n_faces} 0"]
    lines += [" ".join(f"{x:.9f}" for x in v) for v in mesh.vertices]
    lines += ["3 " + " ".join(str(i) for i in f) for f in mesh.faces]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")


def write_lines(path, values):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("".join(f"{v}\n" for v in values))


# ------------------------------------------------------------------------------------ real data
def test_faust_5k(shared_data):
    ds = BCICPDataset(shared_data / "faust_5k")
    names = ds.pair_names()
    assert len(names) == 300 and names[0] == "tr_reg_002__tr_reg_007"
    ds.validate()
    pair = ds.load_pair("tr_reg_000__tr_reg_001")
    assert pair.source.n_vertices == 4999 and pair.target.n_vertices == 5000
    assert len(pair.ground_truth) == 5000 and len(pair.symmetric_ground_truth) == 5000
    assert pair.source.total_area == pytest.approx(1.0)
    np.testing.assert_array_equal(pair.symmetric_ground_truth.source_points, pair.ground_truth.source_points)
    assert not np.array_equal(pair.symmetric_ground_truth.target_points, pair.ground_truth.target_points)
    # the same shape in another pair is the same object (meshes are cached per dataset)
    assert ds.load_pair("tr_reg_000__tr_reg_004").source is pair.source
    inputs = pair.inputs()
    assert isinstance(inputs, PairInputs) and inputs.ground_truth is pair.ground_truth and inputs.landmarks is None


def test_faust_vts_read_as_zero_based_is_caught(shared_data):
    path = shared_data / "faust_5k" / "vtx_5k" / "corres" / "tr_reg_001.vts"
    n = vertex_count(path.parent.parent / "tr_reg_001.off")
    with pytest.raises(GroundTruthError, match="1-based"):
        check_range(read_indices(path, base=0), n, path, "tr_reg_001", base=0)


def test_tosca_within_class(shared_data, tmp_path):
    root = shared_data / "tosca_iso_5k"
    ds = BCICPDataset(root, within_class=True)
    assert len(ds.pair_names()) == 284
    ds.validate()
    wolves = BCICPDataset(root, within_class=True, classes=["wolf"])
    assert wolves.pair_names() == ["wolf0__wolf1", "wolf0__wolf2", "wolf1__wolf2"]
    pair = wolves.load_pair("wolf0__wolf1")
    assert pair.source.n_vertices == 4344 and len(pair.ground_truth) == 5000
    with pytest.raises(DatasetError, match="no pairs of classes"):
        BCICPDataset(root, classes=["unicorn"]).pair_names()
    (tmp_path / "vtx_5k").symlink_to(root / "vtx_5k")
    (tmp_path / "test_pairs.txt").write_text("cat0\tcat1\ncat0\tdog1\n")
    with pytest.raises(DatasetError, match="cross classes"):
        BCICPDataset(tmp_path, within_class=True).pair_names()


def test_caricature(shared_data):
    ds = CaricatureDataset(shared_data / "caricature")
    assert ds.pair_names() == ["homerA__homerB", "headA__headB"]
    ds.validate()
    pair = ds.load_pair("homerA__homerB")
    assert len(pair.ground_truth) == pair.source.n_vertices == 5103 and pair.target.n_vertices == 8018
    lm = pair.landmarks
    assert lm.shape == (5, 2)
    np.testing.assert_array_equal(lm[:, 1], pair.ground_truth.target_points[lm[:, 0]])
    # rows 1 and 2 are homer's right and left hand: mirror images across x = 0 with 0-based ids
    hands = pair.source.vertices[lm[1:3, 0]]
    assert hands[0, 0] < -0.1 < 0.1 < hands[1, 0]
    assert abs(hands[0, 0] + hands[1, 0]) < 0.02 and abs(hands[0, 1] - hands[1, 1]) < 0.02


@pytest.mark.slow
def test_cat_lion(shared_data):
    ds = CatLionDataset(shared_data / "cat_lion")
    ds.validate()
    pair = ds.load_pair("lion-00__cat-00")
    assert pair.source.n_vertices == 5000 and pair.target.n_vertices == 7207
    assert pair.initial_map.shape == (5000,) and pair.landmarks.shape == (20, 2)
    dense = pair.ground_truth.target_points
    # landmarks.txt holds (cat, lion) rows: converted to (lion, cat), they agree with lion2cat exactly
    np.testing.assert_array_equal(dense[pair.landmarks[:, 0]], pair.landmarks[:, 1])
    markers = pair.extra_ground_truths["markers"]
    assert len(markers) == 55
    # sparse (Sumner markers) and dense (lion2cat) ground truth agree up to lion2cat's approximation
    d = pair_distances(HeatGeodesics(), pair.target, dense[markers.source_points], markers.target_points)
    print(f"cat/lion markers vs lion2cat: median {np.median(d):.4f}, max {d.max():.4f}")
    assert np.median(d) < 0.05 and d.max() < 0.15
    swapped = CatLionDataset(shared_data / "cat_lion", ground_truth="markers").load_pair("lion-00__cat-00")
    assert len(swapped.ground_truth) == 55 and "lion2cat" in swapped.extra_ground_truths


@pytest.mark.slow
def test_scape(shared_data, rng):
    ds = SCAPEDataset(shared_data / "scape")
    assert len(ds.pair_names()) == 20 and ds.pair_names()[0] == "mesh000__mesh052"
    ds.validate()
    with pytest.warns(UserWarning, match="pinched"):
        pair = SCAPEDataset(shared_data / "scape", pairs=[["mesh052", "mesh053"]]).load_pair("mesh052__mesh053")
    assert len(pair.ground_truth) == 12500
    features = pair.extra_ground_truths["features"]
    assert len(features) == 36 and ds.feature_names()[29] == "tip of nose"
    # sparse features and the dense identity agree where they overlap: same errors for any map
    p2p = rng.integers(0, pair.target.n_vertices, pair.source.n_vertices)
    sparse = point_errors(p2p, pair.target, features, HeatGeodesics())
    dense_at_features = pair_distances(HeatGeodesics(), pair.target, p2p[features.source_points], features.source_points)
    np.testing.assert_allclose(sparse, dense_at_features / np.sqrt(pair.target.total_area))
    sym = pair.extra_ground_truths["features_symmetric"]
    assert sym.target_points[0] == features.target_points[1] and sym.target_points[10] == features.target_points[10]
    feature_ds = SCAPEDataset(shared_data / "scape", ground_truth="features", pairs="all")
    assert len(feature_ds.pair_names()) == 21 * 20 // 2


def test_faust_registrations(shared_data):
    ds = FaustRegistrationsDataset(shared_data / "faust_registrations")
    assert len(ds.pair_names()) == 190
    ds.validate()
    pair = ds.load_pair("tr_reg_000__tr_reg_004")
    np.testing.assert_array_equal(pair.ground_truth.target_points, np.arange(6890))


def test_shrec07_plane_bird(shared_data):
    """The shared Plane and Bird classes read as they are: 0-based feature ids, the benchmark's feature
    names, symmetric pairs swapped in the symmetric ground truth, which gives the symmetry-aware score."""
    root = shared_data / "shrec07_plane_bird"
    ds = SHREC07Dataset(root)
    names = ds.pair_names()
    assert len(names) == 2 * 190 and names[0] == "61__62" and names[-1] == "259__260"
    assert {ds.pair_group(n) for n in names} == {"plane", "bird"} and ds.pair_group("241__260") == "bird"
    ds.validate()
    # 0-based: the coordinates on each .vts row are those of that vertex of the raw file (and not of its neighbours)
    for shape in ("61", "75", "241", "257"):
        rows = np.loadtxt(root / "Corrs" / f"{shape}.vts")
        raw = load_mesh(root / "Meshes" / f"{shape}.off", normalize=False, validate=False)
        ids = rows[:, 0].astype(np.int64)
        np.testing.assert_allclose(raw.vertices[ids], rows[:, 1:], atol=1e-5)
        assert np.linalg.norm(raw.vertices[np.minimum(ids + 1, raw.n_vertices - 1)] - rows[:, 1:], axis=1).max() > 0.1
    assert ds.feature_names(4)[7] == "tip of rudder" and ds.feature_names(13)[5] == "end of the bird"
    plane, bird = ds.load_pair("61__62"), ds.load_pair("241__242")
    assert plane.source.n_vertices == 5400 and len(plane.ground_truth) == 11 and len(bird.ground_truth) == 12
    # (birds are posed, wings at different angles: a looser mirror check)
    for pair, swapped, fixed, tol in ((plane, [(1, 2), (5, 6), (9, 10)], [0, 3, 4, 7, 8], 0.05),
                                      (bird, [(1, 9), (2, 8), (3, 7), (4, 6)], [0, 5, 10, 11], 0.25)):
        gt, sym = pair.ground_truth.target_points, pair.symmetric_ground_truth.target_points
        np.testing.assert_array_equal(pair.symmetric_ground_truth.source_points, pair.ground_truth.source_points)
        for a, b in swapped:
            assert sym[a] == gt[b] and sym[b] == gt[a]
        np.testing.assert_array_equal(sym[fixed], gt[fixed])
        # the swapped features are mirror images: about equally far from a feature on the symmetry plane
        x = pair.target.vertices[gt]
        for a, b in swapped:
            da, db = np.linalg.norm(x[a] - x[fixed[0]]), np.linalg.norm(x[b] - x[fixed[0]])
            assert abs(da - db) < tol * max(da, db)
    # a map that sends each feature to its mirror image is wrong by the ground truth and right up to symmetry
    mirrored = plane.symmetric_ground_truth.vertex_map(plane.source)
    direct = point_errors(mirrored, plane.target, plane.ground_truth, HeatGeodesics())
    symmetric = point_errors(mirrored, plane.target, plane.symmetric_ground_truth, HeatGeodesics())
    assert direct.mean() > 0.1 and direct[[0, 3, 4, 7, 8]].max() < 1e-9
    np.testing.assert_allclose(symmetric_aware(direct, symmetric), 0, atol=1e-9)


def test_shrec07_landmarks_and_held_out_features(shared_data):
    root = shared_data / "shrec07_plane_bird"
    ds = SHREC07Dataset(root, classes=[4, 13], landmarks={4: [0, 1, 2, 7, 8]})
    plane, bird = ds.load_pair("61__62"), ds.load_pair("241__242")
    np.testing.assert_array_equal(plane.landmarks[:, 0], plane.ground_truth.source_points[[0, 1, 2, 7, 8]])
    np.testing.assert_array_equal(plane.landmarks[:, 1], plane.ground_truth.target_points[[0, 1, 2, 7, 8]])
    held_out = plane.extra_ground_truths["held_out"]
    np.testing.assert_array_equal(held_out.target_points, plane.ground_truth.target_points[[3, 4, 5, 6, 9, 10]])
    assert bird.landmarks is None and not bird.extra_ground_truths  # no landmarks asked for class 13
    with pytest.raises(DatasetError, match="landmark feature 11 asked for"):
        SHREC07Dataset(root, classes=[4], landmarks={4: [0, 11]}).validate(["61__62"])
    with pytest.raises(DatasetError, match="distinct feature numbers"):
        SHREC07Dataset(root, landmarks={4: [0, 0]})


def test_missing_root_names_path_and_setting(tmp_path):
    with pytest.raises(DatasetError, match="ELASTIC_BENCH_DATA") as err:
        BCICPDataset(tmp_path / "nowhere")
    assert "nowhere" in str(err.value)


# ------------------------------------------------------------------------------------ SHREC'07
@pytest.fixture
def shrec_root(tmp_path):
    """Three models: 1 and 2 (class 1, human), 21 (class 2, cup); four features per class-1 model."""
    for shape_id in (1, 2, 21):
        write_off(tmp_path / "Meshes" / f"{shape_id}.off", icosphere(1))
    sphere = icosphere(1)
    for shape_id, ids in ((1, [0, 5, 7, 9]), (2, [3, 5, 8, 11]), (21, [1, 2])):
        rows = [f"{i} {' '.join(f'{x:.6f}' for x in sphere.vertices[i])}" for i in ids]
        write_lines(tmp_path / "Corrs" / f"{shape_id}.vts", rows)
    (tmp_path / "Corrs" / "c1.info").write_text("0: left hand\n1: right hand\n2: nose\n3: top of head\n")
    (tmp_path / "Corrs" / "1.sym.info").write_text("0 1\n2\n\n3\n")
    write_off(tmp_path / "Meshes" / "99.off", icosphere(1))  # no Corrs/99.vts: not part of the dataset
    return tmp_path


def test_shrec07_layout(shrec_root):
    ds = SHREC07Dataset(shrec_root)
    assert ds.pair_names() == ["1__2"]  # pairs only within a class; class 2 has one model
    ds.validate()
    pair = ds.load_pair("1__2")
    np.testing.assert_array_equal(pair.ground_truth.source_points, [0, 5, 7, 9])
    np.testing.assert_array_equal(pair.ground_truth.target_points, [3, 5, 8, 11])
    np.testing.assert_array_equal(pair.symmetric_ground_truth.target_points, [5, 3, 8, 11])
    assert ds.feature_names(1)[2] == "nose"
    assert SHREC07Dataset(shrec_root, pairs="ordered").pair_names() == ["1__2", "2__1"]
    with pytest.raises(DatasetError, match="classes"):
        SHREC07Dataset(shrec_root, classes=[5])


def test_shrec07_errors(shrec_root):
    write_lines(shrec_root / "Corrs" / "2.vts", ["3 0 0 0", "5 0 0 0"])
    with pytest.raises(GroundTruthError, match="features"):
        SHREC07Dataset(shrec_root).validate()
    write_lines(shrec_root / "Corrs" / "2.vts", ["3 0 0 0", "5 0 0 0", "8 0 0 0", "42 0 0 0"])
    with pytest.raises(GroundTruthError, match="out of range"):
        SHREC07Dataset(shrec_root).validate()
    write_lines(shrec_root / "Corrs" / "2.vts", ["3", "5", "8", "11"])
    with pytest.raises(GroundTruthError, match="4 columns"):
        SHREC07Dataset(shrec_root).validate()


def test_symmetry_groups_are_checked():
    np.testing.assert_array_equal(symmetry_permutation([[0, 1], [2], [3, 4, 5]], 6, "x"), [1, 0, 2, 5, 4, 3])
    with pytest.raises(GroundTruthError, match="twice"):
        symmetry_permutation([[0, 1], [1, 2]], 3, "x")


# ------------------------------------------------------------------------------------ folder
@pytest.fixture
def folder_root(tmp_path):
    source, target = icosphere(1), icosphere(2)
    write_off(tmp_path / "meshes" / "a.off", source)
    write_off(tmp_path / "meshes" / "b.off", target)
    (tmp_path / "pairs.txt").write_text("# my pairs\na b\n")
    write_lines(tmp_path / "maps" / "a__b.txt", np.arange(source.n_vertices))  # dense
    write_lines(tmp_path / "maps" / "a__b.sym.txt", ["0 1", "2 3"])  # sparse
    write_lines(tmp_path / "landmarks" / "a__b.txt", ["0 0", "5 7"])
    write_lines(tmp_path / "initial_maps" / "a__b.txt", np.zeros(source.n_vertices, dtype=int))
    return tmp_path


def test_folder_dataset(folder_root):
    ds = FolderDataset(folder_root)
    assert ds.pair_names() == ["a__b"]
    ds.validate()
    pair = ds.load_pair("a__b")
    assert len(pair.ground_truth) == 42 and pair.target.n_vertices == 162
    np.testing.assert_array_equal(pair.symmetric_ground_truth.target_points, [1, 3])
    np.testing.assert_array_equal(pair.landmarks, [[0, 0], [5, 7]])
    assert pair.initial_map.shape == (42,)


@pytest.mark.parametrize(
    "content, match",
    [
        (np.arange(41), "41 lines, but"),  # wrong length
        (np.arange(42) + 200, "out of range"),  # out of range
        ([f"{i} 0" for i in range(1, 43)], "is the file 1-based"),  # 1-based content read as 0-based
        ([*range(41), 2.5], "not a vertex index"),  # not an integer
        (["0 1 2"], "one \\(dense\\) or two"),  # wrong column count
    ],
)
def test_folder_ground_truth_errors(folder_root, content, match):
    write_lines(folder_root / "maps" / "a__b.txt", content)
    with pytest.raises(GroundTruthError, match=match):
        FolderDataset(folder_root).validate()


def test_one_based_file_with_zero_is_caught(folder_root):
    write_lines(folder_root / "maps" / "a__b.txt", np.arange(42))
    (folder_root / "maps" / "a__b.sym.txt").unlink()
    (folder_root / "landmarks" / "a__b.txt").unlink()
    (folder_root / "initial_maps" / "a__b.txt").unlink()
    with pytest.raises(GroundTruthError, match="contains 0"):
        FolderDataset(folder_root, index_base=1).validate()


def test_missing_files_are_named(folder_root):
    (folder_root / "maps" / "a__b.txt").unlink()
    with pytest.raises(DatasetError, match="a__b.txt: missing"):
        FolderDataset(folder_root).validate()
    (folder_root / "meshes" / "b.off").unlink()
    with pytest.raises(DatasetError, match="no mesh file for shape 'b'"):
        FolderDataset(folder_root).validate()
    with pytest.raises(DatasetError, match="no pair"):
        FolderDataset(folder_root).load_pair("b__a")


# ------------------------------------------------------------------------------------ published maps
def bcicp_with_map(root, lines, folder="WKSini_direct") -> None:
    """A two-shape BCICP layout (icospheres, identity .vts) with one published map file of ``lines``."""
    sphere = icosphere(1)
    for shape in ("A", "B"):
        write_off(root / "vtx_5k" / f"{shape}.off", sphere)
        (root / "vtx_5k" / "corres").mkdir(parents=True, exist_ok=True)
        (root / "vtx_5k" / "corres" / f"{shape}.vts").write_text("\n".join(str(i + 1) for i in range(sphere.n_vertices)))
    (root / "test_pairs.txt").write_text("A\tB\n")
    (root / "vtx_5k" / "maps" / folder).mkdir(parents=True, exist_ok=True)
    (root / "vtx_5k" / "maps" / folder / "A_B.map").write_text("\n".join(lines) + "\n")


def test_published_maps_both_index_bases(tmp_path):
    n = icosphere(1).n_vertices
    bcicp_with_map(tmp_path / "one", [str(n - i) for i in range(n)])  # 1-based, reversed
    pair = BCICPDataset(tmp_path / "one", symmetric=False, maps="WKSini_direct").load_pair("A__B")
    np.testing.assert_array_equal(pair.initial_map, np.arange(n)[::-1])
    bcicp_with_map(tmp_path / "zero", [str(i) for i in range(n)], folder="BIM")  # BIM maps are 0-based
    pair = BCICPDataset(tmp_path / "zero", symmetric=False, maps="BIM").load_pair("A__B")
    np.testing.assert_array_equal(pair.initial_map, np.arange(n))
    explicit = BCICPDataset(tmp_path / "one", symmetric=False, maps="WKSini_direct", maps_index_base=0)
    with pytest.raises(Exception, match="A_B.map"):  # read as 0-based, index n is out of range
        explicit.validate()


@pytest.mark.parametrize("case, lines, message", [
    ("nan", lambda n: ["NaN"] * 3 + [str(i + 1) for i in range(3, n)], "3 of 42 entries are NaN"),
    ("short", lambda n: [str(i + 1) for i in range(n - 1)], "41 lines, but A has 42 vertices"),
    ("range", lambda n: [str(n + 1)] + [str(i + 1) for i in range(1, n)], "A_B.map"),
    ("zero", lambda n: ["0"] + [str(i + 1) for i in range(1, n)], "contains 0"),
])
def test_bad_published_maps_fail_before_work_naming_the_file(tmp_path, case, lines, message):
    bcicp_with_map(tmp_path, lines(icosphere(1).n_vertices))
    with pytest.raises((DatasetError, GroundTruthError), match=message):
        BCICPDataset(tmp_path, symmetric=False, maps="WKSini_direct").validate()


def test_missing_published_map_names_the_file(tmp_path):
    bcicp_with_map(tmp_path, ["1"] * 42)
    with pytest.raises(DatasetError, match=r"maps/WKSini_symm/A_B.map: missing \(published map 'WKSini_symm'"):
        BCICPDataset(tmp_path, symmetric=False, maps="WKSini_symm").validate()
    with pytest.raises(DatasetError, match="maps_index_base"):
        BCICPDataset(tmp_path, maps="BIM", maps_index_base=2)


def test_published_maps_of_the_shared_sets_load(shared_data):
    faust = BCICPDataset(shared_data / "faust_5k", maps="WKSini_symm")
    tosca = BCICPDataset(shared_data / "tosca_iso_5k", within_class=True, maps="WKSini_direct")
    for ds in (faust, tosca):
        name = ds.pair_names()[0]
        pair = ds.load_pair(name)
        assert pair.initial_map.shape == (pair.source.n_vertices,) and pair.initial_map.max() < pair.target.n_vertices
        assert any(p.name.endswith(".map") for p in ds.input_files(name))  # part of the pair's input digest
