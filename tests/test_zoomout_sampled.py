"""ZoomOut on farthest-point samples (the ZoomOut paper's fast variant, an approximate option)."""

import numpy as np
import pytest

from elastic_bench.bases.elastic import ElasticBasis
from elastic_bench.bases.laplace import LaplaceBeltramiBasis
from elastic_bench.core.correspondence import PairInputs
from elastic_bench.methods.init import IdentityInit
from elastic_bench.core.mesh import Mesh
from elastic_bench.methods.pipeline import Method, Stage, run_method
from elastic_bench.methods.refine import ZoomOut
from elastic_bench.methods.refine.sampled import SampledZoomOut, sample_mesh
from meshes import icosphere


@pytest.fixture(scope="module")
def pair():
    source = icosphere(3).normalized()
    bumpy = source.vertices * (1.0 + 0.03 * np.random.default_rng(3).standard_normal((source.n_vertices, 1)))
    target = Mesh(bumpy * np.array([1.0, 1.15, 0.9]), source.faces, "bumpy").normalized()
    return source, target


@pytest.fixture(scope="module", params=["lb", "elastic"])
def bases(request, pair):
    builder = LaplaceBeltramiBasis(k=30) if request.param == "lb" else ElasticBasis(k=30)
    return tuple(builder.compute(mesh) for mesh in pair)


@pytest.mark.parametrize("regularized", [True, False])
def test_with_every_vertex_as_a_sample_it_is_the_faithful_zoomout(pair, bases, regularized):
    start = IdentityInit(6)(PairInputs("p", *pair), *bases)
    faithful = ZoomOut(6, 30, step=2, regularized=regularized)(start, *bases)
    sampled = SampledZoomOut(6, 30, step=2, regularized=regularized, samples=10**6)(start, *bases, pair=PairInputs("p", *pair))
    np.testing.assert_array_equal(sampled.p2p, faithful.p2p)
    np.testing.assert_allclose(sampled.fmap, faithful.fmap, atol=1e-10)
    assert sampled.history[-1]["final"] and sampled.history[-1]["full_resolution"]


def test_few_samples_keep_a_true_start_near_the_truth(pair, bases):
    """The target is the source deformed, so the identity is the true map: from it, 300 of 642 vertices as
    samples end far closer to the truth than a random map (about 0.36 on these unit-area shapes)."""
    from elastic_bench.core.correspondence import Correspondence

    truth = np.arange(pair[0].n_vertices)
    sampled = SampledZoomOut(6, 30, samples=300)(Correspondence(truth), *bases, pair=PairInputs("p", *pair))
    assert sampled.p2p.shape == truth.shape and sampled.history[0]["samples"] == 300
    error = np.linalg.norm(pair[1].vertices[sampled.p2p] - pair[1].vertices[truth], axis=1).mean()
    shuffled = np.random.default_rng(0).permutation(truth)
    assert error < 0.08 < 0.25 * np.linalg.norm(pair[1].vertices[shuffled] - pair[1].vertices[truth], axis=1).mean()


def test_samples_are_spread_and_their_cells_carry_the_whole_mass(pair):
    mesh = pair[0]
    mass = mesh.mass("voronoi")
    points = sample_mesh(mesh, 100, mass)
    assert np.unique(points.vertices).size == 100 and points.weights.min() > 0
    assert np.isclose(points.weights.sum(), mass.sum())


def test_the_pipeline_hands_the_meshes_to_the_stage(pair, bases):
    method = Method("m", (Stage("b", IdentityInit(6), True), Stage("b", SampledZoomOut(6, 20, samples=200), False)))
    result, _ = run_method(method, PairInputs("p", *pair), {"b": bases})
    assert result.p2p.shape == (pair[0].n_vertices,)


def test_bad_settings_are_refused_before_work(bases):
    with pytest.raises(ValueError, match="samples >= 1"):
        SampledZoomOut(samples=0)
    with pytest.raises(ValueError, match="orthonormalized bases only"):
        SampledZoomOut(fast=False)
    start = IdentityInit(6)(PairInputs("p", None, None), *bases)
    with pytest.raises(ValueError, match="needs the pair's meshes"):
        SampledZoomOut(6, 20)(start, *bases)
