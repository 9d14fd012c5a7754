"""The BCICP release's initial-map objective (elastic_bench.methods.init.orientation): its discrete operators, its
gradient, its minimizer, and the sign of its orientation term on a mirrored shape."""

import numpy as np
import pytest

from elastic_bench.bases.cache import BasisCache
from elastic_bench.bases.laplace import LaplaceBeltramiBasis
from elastic_bench.core.correspondence import PairInputs
from elastic_bench.datasets import BCICPDataset
from elastic_bench.evaluation.evaluate import point_errors
from elastic_bench.evaluation.geodesics import GeodesicCache, HeatGeodesics
from elastic_bench.core.ground_truth import GroundTruth
from elastic_bench.methods.init import InitializerError, OrientedDescriptorInit
from elastic_bench.core.mesh import Mesh
from elastic_bench.methods.init import orientation as of
from tests.meshes import open_grid


def test_face_gradient_and_field_operator_are_exact_on_linear_functions():
    bumpy = open_grid(7, 6, bump=0.0)
    grid = Mesh(bumpy.vertices * [1.0, 1.0, 0.0], bumpy.faces, "flat grid")    # in the z = 0 plane
    a = np.array([0.7, -1.3, 0.0])
    values = grid.vertices @ a
    assert np.allclose(of.face_gradient(grid, values), a)
    field = np.tile([0.2, 0.5, 0.0], (grid.n_faces, 1))
    weak = of.vector_field_operator(grid, field) @ values
    assert np.allclose(weak / grid.mass("barycentric"), field[0] @ a)   # <V, grad g> at every vertex


def _random_terms(rng, k, n_desc):
    sym = lambda m: m + m.T                                                  # noqa: E731
    return {"coefficients": rng.standard_normal((k, n_desc)),
            "multiplication": [sym(rng.standard_normal((k, k))) for _ in range(n_desc)],
            "orientation": [rng.standard_normal((k, k)) for _ in range(n_desc)],
            "eigenvalues": np.sort(rng.random(k)) * 10}


@pytest.mark.parametrize("mode", of.MODES)
def test_gradient_matches_finite_differences_and_the_minimizer_is_stationary(mode):
    rng = np.random.default_rng(3)
    energy = of.OrientedEnergy(_random_terms(rng, 6, 3), _random_terms(rng, 6, 3), mode, 0.1, 1.0, 0.1, 0.1)
    C, D = rng.standard_normal((6, 6)), rng.standard_normal((6, 6))
    h = 1e-6
    numeric = (energy.energy(C + h * D) - energy.energy(C - h * D)) / (2 * h)
    assert numeric == pytest.approx(np.sum(energy.gradient(C) * D), rel=1e-6)
    first = np.eye(6)[:, 0] * 0.8
    best = of.minimize(energy, first)
    assert np.array_equal(best[:, 0], first)
    assert np.abs(energy.gradient(best)[:, 1:]).max() < 1e-7 * np.abs(energy.gradient(np.zeros((6, 6)))).max()
    for _ in range(5):
        step = rng.standard_normal((6, 6)) * 1e-3
        step[:, 0] = 0
        assert energy.energy(best + step) > energy.energy(best)


def test_bad_settings_are_one_line_errors():
    with pytest.raises(InitializerError, match="mode must be one of"):
        OrientedDescriptorInit(mode="mirror")
    with pytest.raises(InitializerError, match="energy_step"):
        OrientedDescriptorInit(n_energies=10, energy_step=20)


@pytest.mark.slow
@pytest.mark.parametrize("target", ["tr_reg_000", "tr_reg_001"])
def test_release_orientation_term_has_the_right_sign(shared_data, target):
    """From FAUST tr_reg_000 to the mirror image (x reflected, faces flipped) of itself or of another pose,
    vertex i -> its own image reverses the orientation and i -> the image of its left-right partner
    preserves it. The reversing term lands on the reflection. The preserving term pulls towards the
    partner as beta grows and wins at beta = 100 on the copy; at the release's beta = 0.1 (0.1 of the other
    terms at C = I) it is too weak to overturn the reflection, which the other terms favour on such a pair
    (measured: preserving error 0.53 on the copy, 0.41 on the other pose).
    The copy of itself satisfies every other term exactly at C = I: the release's special case of alpha."""
    root = shared_data / "faust_5k"
    pair = BCICPDataset(root, pairs=[["tr_reg_000", target]]).load_pair(f"tr_reg_000__{target}")
    mirrored = Mesh(pair.target.vertices * [-1.0, 1.0, 1.0], pair.target.faces[:, ::-1], name=f"{target} mirrored")
    corres = lambda name, kind: np.loadtxt(root / f"vtx_5k/corres/{name}.{kind}", dtype=np.int64) - 1  # noqa: E731
    source_points = corres("tr_reg_000", "vts")
    truths = {"preserving": GroundTruth(source_points, corres(target, "sym.vts"), "i -> left-right partner"),
              "reversing": GroundTruth(source_points, corres(target, "vts"), "i -> i")}
    cache, judge, rows = BasisCache(), HeatGeodesics(), GeodesicCache()
    lb = [cache.get(LaplaceBeltramiBasis(k=50), m) for m in (pair.source, mirrored)]

    def errors(mode, beta=0.1):
        init = OrientedDescriptorInit(mode=mode, energy_step=10, beta=beta)
        p2p = init(PairInputs("mirror", pair.source, mirrored), *lb).p2p
        return {name: point_errors(p2p, mirrored, truth, judge, rows).mean() for name, truth in truths.items()}

    symmetric, direct, strong = errors("symmetric"), errors("direct"), errors("direct", beta=100.0)
    assert symmetric["reversing"] < 0.1 < symmetric["preserving"]
    assert strong["preserving"] < direct["preserving"] and strong["reversing"] > direct["reversing"]
    if target == "tr_reg_000":
        assert strong["preserving"] < strong["reversing"]
