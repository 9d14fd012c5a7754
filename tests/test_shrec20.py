"""The SHREC'20 loader: shared point ids make the ground truth, ids on one animal only drop out,
landmarks come from named ids, and bad files are clear errors."""

import numpy as np
import pytest
import scipy.io
from omegaconf import OmegaConf

from elastic_bench.datasets import DatasetError, SHREC20Dataset
from elastic_bench.core.ground_truth import GroundTruthError
from elastic_bench.core.mesh import load_mesh
from elastic_bench.core.paths import experiments_dir
from tests.meshes import icosphere

FIG8_LANDMARKS = list(OmegaConf.load(experiments_dir() / "fig8_shrec20.yaml").dataset.landmarks)


def test_the_papers_twenty_pairs(shared_data):
    ds = SHREC20Dataset(shared_data / "shrec20_lores")
    names = ds.pair_names()
    assert len(names) == 20 and names[0] == "giraffe_a__giraffe_b" and names[-1] == "dog__giraffe_a"
    assert [ds.pair_group(n) for n in names] == [f"test set {s}" for s in (1, 2, 3, 4) for _ in range(5)]
    ds.validate()


def test_ids_on_one_animal_only_drop_out(shared_data):
    """rhino has point 3 (its single horn), the cow has 52/53 (horns) instead: rhino -> cow keeps the
    ids both have, in id order, and the 1-based ``verts`` become 0-based vertices that sit on the points."""
    root = shared_data / "shrec20_lores"
    pair = SHREC20Dataset(root).load_pair("rhino__cow")
    rhino, cow = (scipy.io.loadmat(root / "gts" / f"{a}.mat") for a in ("rhino", "cow"))
    ids_r, ids_c = rhino["points"].ravel(), cow["points"].ravel()
    shared = np.intersect1d(ids_r, ids_c)
    assert 3 in ids_r and 3 not in shared and 52 in ids_c and 52 not in shared
    assert len(pair.ground_truth) == shared.size < min(ids_r.size, ids_c.size)
    at = {i: k for k, i in enumerate(ids_r)}
    np.testing.assert_array_equal(pair.ground_truth.source_points, [rhino["verts"].ravel()[at[i]] - 1 for i in shared])
    # 1-based: the vertex is the one nearest the labelled centroid (the raw file's coordinates)
    raw = load_mesh(root / "models" / "cow.obj", normalize=False, validate=False)
    gap = np.linalg.norm(raw.vertices[pair.ground_truth.target_points] - cow["centroids"][np.isin(ids_c, shared)], axis=1)
    assert np.median(gap) < 0.02 * np.ptp(raw.vertices, axis=0).max()


def test_fig8_landmarks_are_on_every_animal(shared_data):
    ds = SHREC20Dataset(shared_data / "shrec20_lores", landmarks=FIG8_LANDMARKS)
    for name in ds.pair_names():
        pair = ds.load_pair(name)
        assert pair.landmarks.shape == (8, 2)
        held_out = pair.extra_ground_truths["held_out"]
        assert len(held_out) == len(pair.ground_truth) - 8
        assert not set(held_out.source_points) & set(pair.landmarks[:, 0])


@pytest.fixture
def shrec20_root(tmp_path):
    sphere = icosphere(1)
    for animal, points, verts in (("a", [1, 2, 3, 7], [1, 5, 7, 9]), ("b", [1, 2, 7, 9], [4, 6, 8, 12])):
        (tmp_path / "models").mkdir(exist_ok=True)
        (tmp_path / "models" / f"{animal}.obj").write_text(
            "".join(f"v {x} {y} {z}\n" for x, y, z in sphere.vertices)
            + "".join(f"f {i + 1} {j + 1} {k + 1}\n" for i, j, k in sphere.faces))
        (tmp_path / "gts").mkdir(exist_ok=True)
        scipy.io.savemat(tmp_path / "gts" / f"{animal}.mat", {"points": np.array(points, np.uint8)[:, None],
                                                               "verts": np.array(verts, np.uint16)[:, None]})
    (tmp_path / "test-sets").mkdir()
    for number in (1, 2, 3, 4):
        (tmp_path / "test-sets" / f"test-set{number}.txt").write_text("a,b\n" if number == 1 else "b,a\n")
    return tmp_path


def test_layout_and_landmarks(shrec20_root):
    ds = SHREC20Dataset(shrec20_root, landmarks=[7, 1])
    assert ds.pair_names() == ["a__b", "b__a"]
    pair = ds.load_pair("a__b")
    np.testing.assert_array_equal(pair.ground_truth.source_points, [0, 4, 8])   # ids 1, 2, 7 (1-based verts)
    np.testing.assert_array_equal(pair.ground_truth.target_points, [3, 5, 7])
    np.testing.assert_array_equal(pair.landmarks, [[8, 7], [0, 3]])            # in the order given: 7, then 1
    np.testing.assert_array_equal(pair.extra_ground_truths["held_out"].source_points, [4])
    assert SHREC20Dataset(shrec20_root, test_sets=[1]).pair_names() == ["a__b"]


def test_errors(shrec20_root):
    with pytest.raises(DatasetError, match=r"landmark point ids \[3\] are not on both animals"):
        SHREC20Dataset(shrec20_root, landmarks=[1, 3]).validate()
    with pytest.raises(DatasetError, match="repeat"):
        SHREC20Dataset(shrec20_root, landmarks=[1, 1])
    with pytest.raises(DatasetError, match="test set 5"):
        SHREC20Dataset(shrec20_root, test_sets=[5])
    (shrec20_root / "test-sets" / "test-set2.txt").write_text("a b c\n")
    with pytest.raises(DatasetError, match="should be 'source,target'"):
        SHREC20Dataset(shrec20_root)
    scipy.io.savemat(shrec20_root / "gts" / "b.mat", {"points": np.array([[1], [2]], np.uint8), "verts": np.array([[4], [99]], np.uint16)})
    with pytest.raises(GroundTruthError, match="out of range"):
        SHREC20Dataset(shrec20_root, test_sets=[1]).validate()
    scipy.io.savemat(shrec20_root / "gts" / "b.mat", {"points": np.array([[1], [2]], np.uint8), "verts": np.array([[0], [3]], np.uint16)})
    with pytest.raises(GroundTruthError, match="below the index base 1"):
        SHREC20Dataset(shrec20_root, test_sets=[1]).validate()
    (shrec20_root / "gts" / "b.mat").write_bytes(b"not a mat file")
    with pytest.raises(GroundTruthError, match="not a readable MATLAB file"):
        SHREC20Dataset(shrec20_root, test_sets=[1]).validate()
    (shrec20_root / "gts" / "b.mat").unlink()
    with pytest.raises(DatasetError, match="missing"):
        SHREC20Dataset(shrec20_root, test_sets=[1]).validate()
