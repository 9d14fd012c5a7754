"""Smooth Shells (elastic_bench/methods/smooth_shells/): the shells, fidelity on copies, determinism, the
objective of every level, and clear errors."""

import numpy as np
import pytest

from elastic_bench.bases.laplace import LaplaceBeltramiBasis
from elastic_bench.core.correspondence import PairInputs
from elastic_bench.core.mesh import Mesh, load_mesh
from elastic_bench.methods.smooth_shells.shells import (
    ShellPair, SmoothShellsError, farthest_point_samples, fmap_update, LevelSettings, shell, shell_size, sigmoid_weights,
    vertex_normals,
)
from elastic_bench.methods.smooth_shells.method import SmoothShells, level_schedule
from tests.meshes import icosphere

SMALL = dict(k_max=30, n_levels=8, mcmc_proposals=4, samples=300)


def bumpy(seed: int = 0, amplitude: float = 0.25) -> Mesh:
    """An asymmetric closed surface: an icosphere with random smooth radial bumps (642 vertices)."""
    sphere = icosphere(3)
    u = sphere.vertices / np.linalg.norm(sphere.vertices, axis=1, keepdims=True)
    centres = np.random.default_rng(seed).normal(size=(6, 3))
    centres /= np.linalg.norm(centres, axis=1, keepdims=True)
    radius = 1 + amplitude * np.exp(-4 * ((u[:, None, :] - centres[None]) ** 2).sum(-1)).sum(1)
    return Mesh(u * radius[:, None] * [1.0, 0.8, 1.2], sphere.faces, f"bumpy{seed}").normalized()


def lb(mesh: Mesh, k: int):
    return LaplaceBeltramiBasis(k=k).compute(mesh)


def run(source: Mesh, target: Mesh, **params):
    method = SmoothShells(**{**SMALL, **params})
    k = method.basis_k
    return method(PairInputs("pair", source, target), lb(source, k), lb(target, k))


def rotated(mesh: Mesh, angle: float = 0.6) -> Mesh:
    c, s = np.cos(angle), np.sin(angle)
    rotation = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ np.array([[1, 0, 0], [0, c, s], [0, -s, c]])
    return Mesh(mesh.vertices @ rotation.T + [0.4, -0.3, 0.2], mesh.faces, "moved")


def test_sigmoid_weights_are_one_half_at_k_and_cut_at_the_truncation():
    w = sigmoid_weights(40, width=10, truncation=1e-2)
    assert len(w) == shell_size(40) == 49
    assert w[39] == pytest.approx(0.5) and w[-1] == pytest.approx(1e-2) and w[0] > 0.999
    assert np.all(np.diff(w) < 0)
    small = sigmoid_weights(4)
    assert len(small) == 7 and small[0] == pytest.approx(0.99) and small[-1] == pytest.approx(0.01)


def test_a_shell_with_all_functions_at_full_weight_is_the_shape():
    mesh = bumpy()
    basis = lb(mesh, mesh.n_vertices - 1)
    phi = basis.functions[:, 0, :]
    coefficients = phi.T @ (basis.mass[:, None] * mesh.vertices)
    coarse = shell(phi, coefficients, sigmoid_weights(5))
    fine = shell(phi, coefficients, np.ones(phi.shape[1]))
    assert np.abs(fine - mesh.vertices).max() < 1e-3 * np.abs(mesh.vertices).max()
    assert np.abs(coarse - mesh.vertices).max() > 0.05  # a small shell is smooth, not the shape


@pytest.mark.parametrize("moved", [False, True], ids=["identical", "rigidly_moved"])
def test_a_copy_maps_to_the_identity(moved):
    source = bumpy()
    target = rotated(source) if moved else source
    p2p = run(source, target).p2p
    assert (p2p == np.arange(source.n_vertices)).mean() >= 0.99


@pytest.mark.slow
def test_the_same_seed_gives_the_same_map_and_another_seed_runs_too():
    source, target = bumpy(0), bumpy(0, amplitude=0.35)
    first, second = run(source, target, seed=3), run(source, target, seed=3)
    np.testing.assert_array_equal(first.p2p, second.p2p)
    assert first.history[1]["energies"] == second.history[1]["energies"]
    assert run(source, target, seed=4).history[1]["energies"] != first.history[1]["energies"]


@pytest.mark.parametrize("arap_weight", [0.0, 0.02])
def test_every_level_lowers_its_objective_and_the_mcmc_keeps_its_best(arap_weight):
    source, target = bumpy(0), bumpy(0, amplitude=0.35)
    result = run(source, target, arap_weight=arap_weight)
    steps = {h["step"]: h for h in result.history}
    levels = steps["smooth_shells_hierarchy"]["levels"]
    assert [r["k"] for r in levels] == level_schedule(20, 30, 8)
    for record in levels:
        assert record["objective_after"] <= record["objective_before"] * (1 + 1e-9) + 1e-15, record
    assert any(r["objective_after"] < 0.99 * r["objective_before"] for r in levels)
    mcmc = steps["smooth_shells_mcmc"]
    assert mcmc["energies"][mcmc["best"]] == min(mcmc["energies"])


def test_the_authors_level_schedule():
    levels = level_schedule(20, 500, 50)
    assert len(levels) == 51 and levels[0] == 20 and levels[-1] == 500 and levels == sorted(levels)


def test_too_few_eigenfunctions_is_a_clear_error():
    mesh = bumpy()
    method = SmoothShells(**SMALL)
    with pytest.raises(SmoothShellsError, match=r"k_max = 30 needs 39 LB eigenfunctions"):
        method(PairInputs("pair", mesh, mesh), lb(mesh, 20), lb(mesh, 20))


def test_a_disconnected_mesh_is_a_clear_error():
    a, b = icosphere(2), icosphere(2)
    two = Mesh(np.vstack([a.vertices, b.vertices + 3.0]), np.vstack([a.faces, b.faces + a.n_vertices]), "two_spheres")
    method = SmoothShells(**SMALL)
    basis = lb(two, method.basis_k)
    with pytest.raises(SmoothShellsError, match="2 connected components"):
        method(PairInputs("pair", two, two), basis, basis)


def test_a_basis_without_the_constant_function_is_refused():
    mesh = bumpy()
    method = SmoothShells(**SMALL)
    basis = LaplaceBeltramiBasis(k=method.basis_k, drop_constant=True).compute(mesh)
    with pytest.raises(SmoothShellsError, match="constant eigenfunction"):
        method(PairInputs("pair", mesh, mesh), basis, basis)


@pytest.mark.slow
def test_a_mirrored_human_maps_directly_or_symmetrically(shared_data):
    """FAUST tr_reg_080 against its left-right mirror: the map must be the direct one (vertex i -> i) or
    the intrinsic symmetry (the dataset's .sym.vts), not something else."""
    root = shared_data / "faust_5k" / "vtx_5k"
    human = load_mesh(root / "tr_reg_080.off")
    mirrored = Mesh(human.vertices * [-1.0, 1.0, 1.0], human.faces[:, ::-1], "mirrored")
    p2p = run(human, mirrored, k_max=60, n_levels=12, mcmc_proposals=8, samples=600).p2p
    vts = np.loadtxt(root / "corres" / "tr_reg_080.vts", dtype=int) - 1
    sym = np.loadtxt(root / "corres" / "tr_reg_080.sym.vts", dtype=int) - 1
    errors = {name: np.linalg.norm(mirrored.vertices[p2p[vts]] - mirrored.vertices[truth], axis=1).mean()
              for name, truth in (("direct", vts), ("symmetric", sym))}
    assert min(errors.values()) < 0.05, errors  # unit area: a human is about 0.9 tall


def shell_pair(source: Mesh, target: Mesh, k: int = 30, samples: int = 200) -> ShellPair:
    b1, b2 = lb(source, k), lb(target, k)
    return ShellPair(b1.functions[:, 0, :], b2.functions[:, 0, :], b1.mass, b2.mass, b1.eigenvalues, b2.eigenvalues,
                     source.vertices, target.vertices, source.faces, target.faces,
                     farthest_point_samples(source.vertices, samples, 0), farthest_point_samples(target.vertices, samples, 0),
                     source.edges)


def test_the_normals_at_the_samples_are_the_whole_mesh_normals_there_bit_for_bit():
    """The levels sum each sample's normal over its own faces only: it must equal the whole-mesh normal exactly."""
    pair = shell_pair(bumpy(0), bumpy(1))
    deformed = pair.x + np.random.default_rng(0).normal(scale=0.05, size=pair.x.shape)
    whole = vertex_normals(deformed, pair.faces1, pair.incidence1)[pair.samples1]
    np.testing.assert_array_equal(vertex_normals(deformed, pair.sample_faces1, pair.sample_incidence1), whole)
    assert len(pair.sample_faces1) < len(pair.faces1)


def test_the_laplacian_penalized_fmap_solves_each_column_with_its_own_penalty():
    pair = shell_pair(bumpy(0), bumpy(1))
    forward, backward = pair.samples2[::-1].copy(), pair.samples1.copy()
    settings = LevelSettings(laplacian_weight=10.0, area_preservation=False)
    fmap = fmap_update(pair, 12, forward, backward, settings)
    rows1, rows2 = np.concatenate([pair.samples1, backward]), np.concatenate([forward, pair.samples2])
    w = np.sqrt(pair.mass1[rows1])[:, None]
    f1, f2 = w * pair.phi1[rows1, :12], w * pair.phi2[rows2, :12]
    gram, rhs = f1.T @ f1, f1.T @ f2
    penalty = np.sqrt(np.abs(pair.evals1[:12, None] - pair.evals2[None, :12]))
    penalty *= 10.0 * np.abs(gram).mean() / penalty.mean()
    for j in (0, 5, 11):  # column j minimizes ||F1 c - F2_j||^2 + sum_i penalty_ij c_i^2
        np.testing.assert_allclose(fmap[:, j], np.linalg.solve(gram + np.diag(penalty[:, j]), rhs[:, j]), rtol=1e-10, atol=1e-12)
    assert not np.allclose(fmap, np.linalg.solve(gram, rhs))  # the penalty changes the answer
