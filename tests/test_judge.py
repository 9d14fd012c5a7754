"""The judge: the default geodesic backend against exact distances on sliver meshes and on every
shared dataset, and the per-mesh self-check that runs report."""

import json
import re
import warnings

import numpy as np
import pytest

from elastic_bench.evaluation.geodesic_check import (
    GeodesicCheckError,
    GeodesicCheckWarning,
    SelfCheck,
    check_sources,
    deviation,
    sliver_sphere,
)
from elastic_bench.evaluation.geodesics import DijkstraGeodesics, ExactGeodesics, HeatGeodesics
from elastic_bench.core.mesh import load_mesh
from tests.meshes import sliver_plane
from tests.test_geodesics import CountingBackend

BOUND = 0.03  # relative L1 deviation from exact polyhedral geodesics

# A fixed sample of every shared set: the first meshes, and those with the worst-shaped triangles.
DATASET_SAMPLE = {
    "faust_5k": ["vtx_5k/tr_reg_000.off", "vtx_5k/tr_reg_085.off"],
    "tosca_iso_5k": ["vtx_5k/centaur1.off", "vtx_5k/david0.off", "vtx_5k/victoria10.off", "vtx_5k/wolf0.off", "vtx_5k/cat0.off"],
    "caricature": ["homerA.obj", "homerB.obj", "headA.obj", "headB.obj"],
    "cat_lion": ["cat-00.off", "lion-00.off"],
    "scape": ["Meshes/mesh000.off", "Meshes/mesh052.off"],
    "faust_registrations": ["tr_reg_000.off", "tr_reg_004.off"],
    "shrec07_plane_bird": ["Meshes/61.off", "Meshes/245.off", "Meshes/257.off", "Meshes/260.off"],
    "shrec20_lores": ["models/cow.obj", "models/giraffe_a.obj"],
}


def test_the_configured_default_is_the_validated_judge():
    """What every run scores with (conf/geodesics/heat.yaml) is the backend this file validates."""
    from hydra import compose, initialize_config_dir

    from elastic_bench.app.config import build
    from elastic_bench.core.paths import conf_dir

    with initialize_config_dir(config_dir=str(conf_dir()), version_base="1.3"):
        assert build(compose("config"), "eval.geodesics") == HeatGeodesics()


def test_exact_reference_is_exact_on_slivers():
    """On a flat square full of needles the exact backend returns straight-line distances."""
    mesh, plane = sliver_plane()
    sources = check_sources(mesh, 3)
    straight = np.linalg.norm(plane[sources][:, None] - plane[None], axis=2)
    np.testing.assert_allclose(ExactGeodesics().distances(mesh, sources), straight, atol=1e-9)
    found = deviation(HeatGeodesics(), mesh, sources, exact_rows=straight)
    assert found.relative_l1 <= BOUND and found.ok_sign


def test_default_judge_survives_slivers_that_break_the_cotan_heat_method():
    mesh = sliver_sphere()
    angles_above_150 = (mesh.cotangents < -np.sqrt(3)).any(axis=1).mean()
    assert angles_above_150 > 0.1
    sources = check_sources(mesh, 3)
    exact = ExactGeodesics().distances(mesh, sources)
    default = deviation(HeatGeodesics(), mesh, sources, exact)
    cotan = deviation(HeatGeodesics(triangulation="mesh"), mesh, sources, exact)
    print(f"sliver sphere: intrinsic Delaunay heat {default.relative_l1:.4f}, cotan heat {cotan.relative_l1:.4f} "
          f"(min {cotan.min_distance:.4f})")
    assert default.relative_l1 <= BOUND and default.ok_sign
    assert cotan.relative_l1 > BOUND  # the case is a real test: the old judge fails it


@pytest.mark.realdata
@pytest.mark.slow
@pytest.mark.parametrize("dataset", sorted(DATASET_SAMPLE))
def test_default_judge_against_exact_on_every_dataset(shared_data, dataset):
    worst = 0.0
    for relative in DATASET_SAMPLE[dataset]:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # SCAPE's pinched vertex, TOSCA's open victoria10
            mesh = load_mesh(shared_data / dataset / relative)
        found = deviation(HeatGeodesics(), mesh, check_sources(mesh, 3))
        print(f"{dataset}/{relative}: {found.relative_l1:.4f} (min {found.min_distance:.2e})")
        assert found.ok_sign, f"{relative}: negative distance {found.min_distance}"
        worst = max(worst, found.relative_l1)
    assert worst <= BOUND


def test_self_check_warns_raises_and_caches(tmp_path):
    mesh = sliver_sphere(subdivisions=3)
    cotan = HeatGeodesics(triangulation="mesh")
    with pytest.warns(GeodesicCheckWarning, match="deviate from exact"):
        measured = SelfCheck(bound=1e-4)(cotan, mesh, tmp_path)
    with pytest.raises(GeodesicCheckError, match=re.escape(mesh.name)):
        SelfCheck(bound=1e-4, strict=True)(cotan, mesh, tmp_path)
    counting = CountingBackend(cotan)
    with pytest.warns(GeodesicCheckWarning):
        assert SelfCheck(bound=1e-4)(counting, mesh, tmp_path) == measured
    assert counting.calls == 0  # read back from the cache
    (stored,) = tmp_path.glob("*.json")
    stored.write_text("{not json")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GeodesicCheckWarning)
        assert SelfCheck(bound=1e-4)(counting, mesh, tmp_path) == pytest.approx(measured)
    assert counting.calls == 3 and json.loads(stored.read_text())["relative_l1"] == pytest.approx(measured)


def test_self_check_trivial_cases():
    mesh = sliver_sphere(subdivisions=2)
    assert SelfCheck()(ExactGeodesics(), mesh) == 0.0
    assert np.isnan(SelfCheck(sources=0)(DijkstraGeodesics(), mesh))
    with pytest.raises(GeodesicCheckError, match="bound"):
        SelfCheck(bound=0)
    with pytest.raises(GeodesicCheckError, match="sources"):
        SelfCheck(sources=-1)
