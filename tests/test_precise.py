"""Precise vertex-to-point maps: exactness on a represented map, agreement with pyFM, and errors close
to the vertex map's."""

import numpy as np
import pytest

from elastic_bench.core import fmap as fm
from elastic_bench.bases.elastic import ElasticBasis
from elastic_bench.bases.laplace import LaplaceBeltramiBasis
from elastic_bench.datasets import BCICPDataset, CaricatureDataset
from elastic_bench.evaluation.evaluate import point_errors, point_map_errors
from elastic_bench.evaluation.scores import EvaluationError
from elastic_bench.evaluation.geodesics import HeatGeodesics
from elastic_bench.core.ground_truth import GroundTruth
from elastic_bench.core.precise import point_positions, project_to_triangles, vertex_to_point
from tests.meshes import icosphere


def test_identity_lands_on_the_vertex_itself():
    sphere = icosphere(2)
    basis = LaplaceBeltramiBasis(k=20).compute(sphere)
    faces, bary = vertex_to_point(np.eye(20), basis, basis, sphere)
    assert np.all(np.isin(np.arange(sphere.n_vertices)[:, None], sphere.faces[faces]).ravel())
    np.testing.assert_allclose(point_positions(sphere, faces, bary), sphere.vertices, atol=1e-9)
    assert np.allclose(bary.max(axis=1), 1.0)  # one-hot on the vertex


def test_projection_finds_the_closest_point_on_every_triangle(rng):
    points = rng.normal(size=(30, 4))
    faces = np.array([rng.choice(30, 3, replace=False) for _ in range(40)])
    queries = rng.normal(size=(50, 4))
    face, bary = project_to_triangles(queries, points, faces)
    found = np.einsum("qc,qcd->qd", bary, points[faces[face]])
    got = np.linalg.norm(queries - found, axis=1)
    # brute force: dense barycentric samples of every triangle
    s, t = np.meshgrid(np.linspace(0, 1, 60), np.linspace(0, 1, 60))
    keep = (s + t) <= 1
    w = np.stack([1 - s[keep] - t[keep], s[keep], t[keep]], 1)
    samples = np.einsum("wc,fcd->fwd", w, points[faces]).reshape(-1, 4)
    sampled = np.sqrt(((queries[:, None] - samples[None]) ** 2).sum(-1)).min(axis=1)
    assert np.all(got <= sampled + 1e-12) and np.all(bary >= -1e-12)


@pytest.mark.realdata
@pytest.mark.slow
def test_agrees_with_pyfm_in_the_lb_basis(shared_data):
    from pyFM.spectral.projection_utils import project_pc_to_triangles

    pair = BCICPDataset(shared_data / "faust_5k").load_pair("tr_reg_000__tr_reg_001")
    k = 20
    b1, b2 = (LaplaceBeltramiBasis(k=k).compute(m) for m in (pair.source, pair.target))
    fmap = fm.fmap_from_vertex_map(pair.ground_truth.vertex_map(pair.source), b1, b2, k)
    faces, bary = vertex_to_point(fmap, b1, b2, pair.target, regularized=False)
    # pyFM's adjoint path: its mesh1 is our target, its FM_12 our C12
    theirs_faces, theirs_bary = project_pc_to_triangles(b2.functions[:, 0], np.asarray(pair.target.faces),
                                                        b1.functions[:, 0] @ fmap, n_jobs=1)
    ours = point_positions(pair.target, faces, bary)
    theirs = point_positions(pair.target, np.asarray(theirs_faces), np.asarray(theirs_bary))
    same_point = np.linalg.norm(ours - theirs, axis=1) < 1e-8
    print(f"same point on {same_point.mean():.2%}, same face on {np.mean(faces == theirs_faces):.2%} of vertices")
    assert same_point.mean() >= 0.99


@pytest.mark.realdata
@pytest.mark.slow
def test_precise_error_is_close_to_the_vertex_map(shared_data):
    """On the ground truth's own functional map, the precise map lands within 5% of the vertex map's
    mean error. It is not below it: these ground truths are vertex-to-vertex, so a vertex map can hit
    them exactly while a point between vertices always pays its offset (and the interpolated distance
    of a point is an upper bound, see point_map_errors)."""
    backend = HeatGeodesics()
    cases = [
        (CaricatureDataset(shared_data / "caricature").load_pair("homerA__homerB"), ElasticBasis(k=40)),
        (BCICPDataset(shared_data / "faust_5k").load_pair("tr_reg_000__tr_reg_001"), LaplaceBeltramiBasis(k=40)),
    ]
    for pair, builder in cases:
        b1, b2 = builder.compute(pair.source), builder.compute(pair.target)
        fmap = fm.fmap_from_vertex_map(pair.ground_truth.vertex_map(pair.source), b1, b2, builder.k)
        p2p = fm.vertex_map_from_fmap(fmap, b1, b2)
        faces, bary = vertex_to_point(fmap, b1, b2, pair.target)
        vertex = point_errors(p2p, pair.target, pair.ground_truth, backend).mean()
        precise = point_map_errors(faces, bary, pair.target, pair.ground_truth, backend).mean()
        print(f"{pair.name} ({builder.params()['kind']}, k={builder.k}): vertex map {vertex:.4f}, precise {precise:.4f}")
        assert precise <= 1.05 * vertex


def test_point_map_errors_reject_bad_input():
    sphere = icosphere(1)
    gt = GroundTruth.dense(np.arange(sphere.n_vertices))
    good = (np.zeros(sphere.n_vertices, dtype=int), np.tile([1.0, 0.0, 0.0], (sphere.n_vertices, 1)))
    assert point_map_errors(*good, sphere, gt, HeatGeodesics()).shape == (sphere.n_vertices,)
    with pytest.raises(EvaluationError, match="faces: indices span"):
        point_map_errors(good[0] + sphere.n_faces, good[1], sphere, gt, HeatGeodesics())
    with pytest.raises(EvaluationError, match="sum to 1"):
        point_map_errors(good[0], good[1] * 2, sphere, gt, HeatGeodesics())
    with pytest.raises(EvaluationError, match="shape"):
        point_map_errors(good[0], good[1][:, :2], sphere, gt, HeatGeodesics())
