"""The DiffusionNet feature extractor (elastic_bench/learned/) and init=learned_features (issue 35).

Analytic checks of the operators (gradient of linear functions, frames, HKS and diffusion against dense
matrix exponentials), the network's symmetries (rotation invariance of the HKS network, equivariance to a
vertex renumbering) with small random weights, the state-dict checks, the initializer in the LB and elastic
bases, its errors before work, and that nothing else imports torch. Tests that need torch skip where it is
missing (CI installs the ``learned`` extra). The agreement with the authors' released implementation is
checked outside the package: tests/oracles/diffusionnet_reference.py, results/learned_start/."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import scipy.linalg as sla

from elastic_bench.bases.laplace import LaplaceBeltramiBasis, cotan_laplacian
from elastic_bench.core.mesh import Mesh
from elastic_bench.learned.features import heat_kernel_signature, normalized_positions, shape_inputs
from elastic_bench.learned.operators import gradient_operator, tangent_frames, vertex_normals
from tests.meshes import icosphere, open_grid


def random_state_dict(c_in: int = 16, width: int = 8, c_out: int = 6, n_blocks: int = 2, hidden: int = 8,
                      seed: int = 0, prefix: str = "feature_extractor."):
    """A DiffusionNet state dict of random tensors in the shared weights' layout (small sizes)."""
    torch = pytest.importorskip("torch", reason="the learned extra (torch) is not installed")
    g = torch.Generator().manual_seed(seed)
    r = lambda *shape: torch.randn(*shape, generator=g) / np.sqrt(shape[-1])  # noqa: E731
    state = {"first_lin.weight": r(width, c_in), "first_lin.bias": r(width), "last_lin.weight": r(c_out, width),
             "last_lin.bias": r(c_out)}
    for b in range(n_blocks):
        state[f"block_{b}.diffusion.diffusion_time"] = torch.rand(width, generator=g) * 0.05
        state[f"block_{b}.gradient_features.A_re.weight"] = r(width, width)
        state[f"block_{b}.gradient_features.A_im.weight"] = r(width, width)
        sizes = [3 * width, hidden, width]
        for l in range(2):
            state[f"block_{b}.mlp.miniMLP_mlp_layer_{l:03d}.weight"] = r(sizes[l + 1], sizes[l])
            state[f"block_{b}.mlp.miniMLP_mlp_layer_{l:03d}.bias"] = r(sizes[l + 1])
    return {prefix + k: v for k, v in state.items()}


def write_random_weights(path, **kwargs):
    torch = pytest.importorskip("torch", reason="the learned extra (torch) is not installed")
    torch.save(random_state_dict(**kwargs), path)
    return path


def rotation(seed: int = 3) -> np.ndarray:
    q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    return q * np.sign(np.linalg.det(q))


def full_spectrum(mesh: Mesh):
    """All LB eigenpairs (dense) of a small mesh, barycentric mass, at unit area."""
    m = mesh.mass("barycentric")
    values, vectors = sla.eigh(cotan_laplacian(mesh).toarray(), np.diag(m))
    return m, np.clip(values, 0, None), vectors


# ------------------------------------------------------------------ operators (numpy only)
def test_frames_are_orthonormal_right_handed_and_normal():
    mesh = icosphere(2).normalized()
    normals = vertex_normals(mesh.vertices, mesh.faces)
    frames = tangent_frames(mesh.vertices, normals)
    gram = np.einsum("nij,nkj->nik", frames, frames)
    assert np.allclose(gram, np.eye(3), atol=1e-12)
    assert np.allclose(np.linalg.det(frames), 1.0)
    assert np.allclose(frames[:, 2], normals)
    # on a sphere the vertex normal is (nearly) the radial direction
    radial = mesh.vertices / np.linalg.norm(mesh.vertices, axis=1, keepdims=True)
    assert np.min(np.sum(radial * normals, axis=1)) > 0.99


def test_the_gradient_of_a_linear_function_is_its_tangent_part():
    """On a flat patch the least-squares gradient of f = a . x is exact (up to the small ridge term)."""
    grid = open_grid(7, 6)
    x, y = grid.vertices[:, 0], grid.vertices[:, 1]
    flat = Mesh(np.c_[x, y + 0.3 * x ** 2, np.zeros_like(x)], grid.faces)  # planar, irregular triangles
    a = np.array([0.7, -1.3, 2.0])
    frames = tangent_frames(flat.vertices, vertex_normals(flat.vertices, flat.faces))
    grad = gradient_operator(flat.vertices, flat.edges, frames, ridge=0.0) @ (flat.vertices @ a)
    want = np.einsum("nj,j->n", frames[:, 0], a) + 1j * np.einsum("nj,j->n", frames[:, 1], a)
    assert np.allclose(grad, want, atol=1e-10)
    with_ridge = gradient_operator(flat.vertices, flat.edges, frames) @ (flat.vertices @ a)
    assert np.abs(with_ridge - want).max() < 0.05 * np.abs(want).max()
    # and on a curved surface it is close to the tangent projection
    sphere = icosphere(3)
    frames = tangent_frames(sphere.vertices, vertex_normals(sphere.vertices, sphere.faces))
    grad = gradient_operator(sphere.vertices, sphere.edges, frames, ridge=0.0) @ (sphere.vertices @ a)
    want = np.einsum("nj,j->n", frames[:, 0], a) + 1j * np.einsum("nj,j->n", frames[:, 1], a)
    assert np.median(np.abs(grad - want)) < 0.05 * np.linalg.norm(a)


def test_hks_is_the_diagonal_of_the_heat_kernel():
    mesh = icosphere(1).normalized()
    mass, values, vectors = full_spectrum(mesh)
    times = np.array([0.01, 0.1, 1.0])
    hks = heat_kernel_signature(values, vectors, times)
    d = 1 / np.sqrt(mass)
    sym = d[:, None] * cotan_laplacian(mesh).toarray() * d[None, :]
    for j, t in enumerate(times):
        kernel = d[:, None] * sla.expm(-t * sym) * d[None, :]  # (M^-1 ... ) heat kernel, mass-weighted
        assert np.allclose(hks[:, j], np.diag(kernel), rtol=1e-8, atol=1e-10)


def test_inputs_are_those_of_the_unit_area_shape():
    """Scaling and moving the mesh changes none of the network's inputs (eigenpairs rescaled, positions
    centred at the vertex mean and scaled to unit area)."""
    mesh = icosphere(2).normalized()
    moved = Mesh(3.0 * mesh.vertices + [1.0, -2.0, 0.5], mesh.faces)
    shapes = []
    for m in (mesh, moved):
        lb = LaplaceBeltramiBasis(k=20, mass="barycentric").compute(m)
        shapes.append(shape_inputs(m, "hks", lb.mass, lb.eigenvalues, lb.functions[:, 0, :]))
    assert np.allclose(shapes[0].descriptor, shapes[1].descriptor, rtol=1e-6)
    assert np.allclose(shapes[0].eigenvalues, shapes[1].eigenvalues, rtol=1e-6)
    assert np.allclose(np.abs((shapes[0].gradient - shapes[1].gradient).data).max(), 0, atol=1e-6)
    assert np.allclose(normalized_positions(moved), normalized_positions(mesh))
    assert np.isclose(normalized_positions(moved).mean(0), 0).all()


# ------------------------------------------------------------------ the network (torch)
@pytest.fixture(scope="module")
def torch():
    return pytest.importorskip("torch", reason="the learned extra (torch) is not installed")


def inputs(mesh: Mesh, descriptor: str = "hks", k: int = 40):
    lb = LaplaceBeltramiBasis(k=k, mass="barycentric").compute(mesh)
    return shape_inputs(mesh, descriptor, lb.mass, lb.eigenvalues, lb.functions[:, 0, :])


def test_diffusion_is_the_heat_flow(torch):
    from elastic_bench.learned.diffusionnet import Operators, diffuse

    mesh = icosphere(1).normalized()
    mass, values, vectors = full_spectrum(mesh)
    x = np.random.default_rng(0).normal(size=(mesh.n_vertices, 3))
    times = np.array([0.0, 0.02, 0.3])
    shape = shape_inputs(mesh, "xyz", mass, values, vectors)
    out = diffuse(torch.tensor(x, dtype=torch.float32), torch.tensor(times, dtype=torch.float32), Operators(shape)).numpy()
    stiffness = cotan_laplacian(mesh).toarray()
    for c, t in enumerate(times):  # (M + ...) : x(t) = expm(-t M^-1 W) x(0); t = 0 is clamped to 1e-8
        want = sla.expm(-max(t, 1e-8) * (stiffness / mass[:, None])) @ x[:, c]
        assert np.allclose(out[:, c], want, atol=1e-4)


def test_hks_features_are_invariant_to_rotations_and_follow_a_renumbering(torch):
    """The gradient features are rotation-invariant only when the complex-linear layer is right: a rotated
    mesh gets other tangent frames at every vertex (they are chosen from the global axes)."""
    from elastic_bench.learned.diffusionnet import features
    from elastic_bench.learned.weights import from_state_dict

    weights = from_state_dict(random_state_dict(seed=1))
    mesh = icosphere(2).normalized()
    mesh = Mesh(mesh.vertices * [1.0, 0.8, 1.3], mesh.faces)  # an ellipsoid: gradients are not trivial
    base = features(weights, inputs(mesh))
    turned = features(weights, inputs(Mesh(mesh.vertices @ rotation().T, mesh.faces)))
    assert np.abs(base).max() > 0.1 and base.std(axis=0).min() > 1e-3
    assert np.allclose(turned, base, atol=2e-4 * np.abs(base).max())
    perm = np.random.default_rng(5).permutation(mesh.n_vertices)
    inverse = np.argsort(perm)
    renumbered = Mesh(mesh.vertices[perm], inverse[mesh.faces])
    assert np.allclose(features(weights, inputs(renumbered)), base[perm], atol=2e-4 * np.abs(base).max())
    # a wrong complex product (the imaginary part's sign flipped) is not invariant: the test can fail
    flipped = from_state_dict({k: (-v if "A_im" in k else v) for k, v in random_state_dict(seed=1).items()})
    assert not np.allclose(features(flipped, inputs(mesh)), base, atol=2e-4 * np.abs(base).max())


def test_xyz_features_read_the_positions(torch):
    from elastic_bench.learned.diffusionnet import features
    from elastic_bench.learned.weights import from_state_dict

    weights = from_state_dict(random_state_dict(c_in=3, seed=2))
    mesh = Mesh(icosphere(2).vertices * [1.0, 0.8, 1.3], icosphere(2).faces).normalized()
    base = features(weights, inputs(mesh, "xyz"))
    turned = features(weights, inputs(Mesh(mesh.vertices @ rotation().T, mesh.faces), "xyz"))
    assert not np.allclose(turned, base, atol=1e-3 * np.abs(base).max())
    with pytest.raises(ValueError, match="16"):
        features(from_state_dict(random_state_dict(c_in=16)), inputs(mesh, "xyz"))


def test_the_architecture_is_read_from_the_state_dict(torch):
    from elastic_bench.learned.weights import WeightsError, from_state_dict

    w = from_state_dict(random_state_dict(c_in=3, width=12, c_out=5, n_blocks=3, hidden=7, prefix=""))
    a = w.architecture
    assert (a.c_in, a.width, a.c_out, a.n_blocks, a.mlp_layers) == (3, 12, 5, 3, 2)
    state = random_state_dict()
    missing = {k: v for k, v in state.items() if "block_1.gradient_features.A_im" not in k}
    with pytest.raises(WeightsError, match="A_im"):
        from_state_dict(missing)
    extra = dict(state, **{"feature_extractor.block_0.norm.weight": state["feature_extractor.first_lin.bias"]})
    with pytest.raises(WeightsError, match="unexpected"):
        from_state_dict(extra)
    bad = dict(state, **{"feature_extractor.block_0.diffusion.diffusion_time": torch.zeros(3)})
    with pytest.raises(WeightsError, match="diffusion_time has shape"):
        from_state_dict(bad)
    with pytest.raises(WeightsError, match="not a state dict"):
        from_state_dict({"a": 1.0})


# ------------------------------------------------------------------ the initializer
def test_commutative_fmap_recovers_the_identity_and_a_permutation():
    from elastic_bench.methods.init.learned_features import commutative_fmap

    rng = np.random.default_rng(0)
    coef = rng.normal(size=(10, 40))
    evals = np.sort(rng.uniform(0, 50, 10))
    assert np.allclose(commutative_fmap(coef, coef, evals, evals, 1e-3), np.eye(10), atol=1e-10)
    # without the penalty, any invertible C12 with A1 = C12 A2 is recovered exactly
    c = rng.normal(size=(10, 10))
    assert np.allclose(commutative_fmap(c @ coef, coef, evals, evals + 5.0, 0.0), c, atol=1e-8)
    # the penalty shrinks entries between distant eigenvalues
    shrunk = commutative_fmap(c @ coef, coef, evals, evals, 1e3)
    far = np.abs(evals[:, None] - evals[None, :]) > 20
    assert np.abs(shrunk[far]).mean() < 0.5 * np.abs(c[far]).mean()


def _pair(n_pairs=1):
    from elastic_bench.datasets.synthetic import SyntheticDataset

    return SyntheticDataset(n_pairs=n_pairs, source_vertices=400, target_vertices=450).load_pair("pair00")


@pytest.mark.parametrize("kind", ["lb", "elastic"])
def test_the_initializer_runs_in_a_scalar_basis(torch, tmp_path, kind):
    from elastic_bench.bases.elastic import ElasticBasis
    from elastic_bench.methods.init.learned_features import LearnedFeatureInit

    pair = _pair()
    builder = LaplaceBeltramiBasis(k=40) if kind == "lb" else ElasticBasis(k=40)
    b1, b2 = builder.compute(pair.source), builder.compute(pair.target)
    init = LearnedFeatureInit(weights=str(write_random_weights(tmp_path / "w.pth")), k=12, k_eig=30)
    out = init(pair.inputs(), b1, b2)
    assert out.p2p.shape == (pair.source.n_vertices,) and 0 <= out.p2p.min() and out.p2p.max() < pair.target.n_vertices
    assert out.fmap.shape == (12, 12) and np.isfinite(out.fmap).all()
    assert len(np.unique(out.p2p)) > 20  # not collapsed on a few vertices
    with pytest.raises(ValueError, match="vertices"):
        init(pair.inputs(), b2, b1)


def test_bad_weights_are_refused_before_work(torch, tmp_path):
    from elastic_bench.methods.init.common import InitializerError
    from elastic_bench.methods.init.learned_features import LearnedFeatureInit

    with pytest.raises(InitializerError, match="not found"):
        LearnedFeatureInit(weights=str(tmp_path / "none.pth"))
    hks = write_random_weights(tmp_path / "hks.pth")
    with pytest.raises(InitializerError, match="reads 16 input channels, but descriptor 'xyz' has 3"):
        LearnedFeatureInit(weights=str(hks), descriptor="xyz")
    odd = write_random_weights(tmp_path / "odd.pth", c_in=5)
    with pytest.raises(InitializerError, match="5 input channels"):
        LearnedFeatureInit(weights=str(odd))
    (tmp_path / "junk.pth").write_bytes(b"not a torch archive")
    with pytest.raises(InitializerError, match="could not be read"):
        LearnedFeatureInit(weights=str(tmp_path / "junk.pth"))
    state = random_state_dict()
    state.pop("feature_extractor.last_lin.bias")
    torch.save(state, tmp_path / "keys.pth")
    with pytest.raises(InitializerError, match="last_lin.bias"):
        LearnedFeatureInit(weights=str(tmp_path / "keys.pth"))


def test_the_run_stops_before_work_with_one_line(torch, tmp_path):
    from elastic_bench.app.config import ConfigError
    from elastic_bench.app.runner import run_overrides

    with pytest.raises(ConfigError) as caught:
        run_overrides(["dataset.n_pairs=1", "init=learned_features", f"init.weights={tmp_path / 'missing.pth'}",
                       "method=lb", "report.html=false", "cache.enabled=false"], tmp_path / "run")
    assert "missing.pth" in str(caught.value) and "\n" not in str(caught.value)
    assert not (tmp_path / "run" / "results.csv").exists()


def test_without_torch_the_initializer_says_how_to_install_it(monkeypatch, tmp_path):
    import importlib.util

    from elastic_bench.methods.init.common import InitializerError
    from elastic_bench.methods.init.learned_features import LearnedFeatureInit

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "torch" else real(name, *a))
    with pytest.raises(InitializerError, match=r"\.\[learned\]"):
        LearnedFeatureInit(weights=str(tmp_path / "w.pth"))


def test_nothing_else_imports_torch():
    code = ("import sys; import elastic_bench.app.runner, elastic_bench.publish.figures, elastic_bench.methods.init, "
            "elastic_bench.methods.init.learned_features, elastic_bench.learned.features, elastic_bench.learned.operators; "
            "print('torch' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False", out.stderr


def test_the_shared_faust_weights_give_a_good_start_on_a_clean_pair(torch, shared_data):
    """The shared FAUST HKS weights on a clean test pair (both shapes outside the training shapes 0-79):
    the learned start alone (k = 30, no refinement) maps most points close to their true images."""
    from elastic_bench.datasets.bcicp import BCICPDataset
    from elastic_bench.methods.init.learned_features import LearnedFeatureInit

    weights = shared_data.parent / "models" / "diffusionnet" / "faust_hks.pth"
    if not weights.is_file():
        pytest.skip(f"shared weights not found: {weights}")
    dataset = BCICPDataset(shared_data / "faust_5k", pairs=[["tr_reg_083", "tr_reg_094"]])
    pair = dataset.load_pair(dataset.pair_names()[0])
    lb = LaplaceBeltramiBasis(k=30)
    out = LearnedFeatureInit(weights=str(weights))(pair.inputs(), lb.compute(pair.source), lb.compute(pair.target))
    src, tgt = np.asarray(pair.ground_truth.source_points), np.asarray(pair.ground_truth.target_points)
    # Euclidean distance on the unit-area target between predicted and true images (below the geodesic one)
    dist = np.linalg.norm(pair.target.vertices[out.p2p[src]] - pair.target.vertices[tgt], axis=1)
    assert np.median(dist) < 0.05, np.median(dist)
    # and far better than a map that ignores the features (the same vertex map shuffled)
    shuffled = np.random.default_rng(0).permutation(out.p2p)
    assert np.median(np.linalg.norm(pair.target.vertices[shuffled[src]] - pair.target.vertices[tgt], axis=1)) > 0.2
