"""The closed-form shell Hessian against finite differences of an independently written nonlinear energy."""

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp

from elastic_bench.bases.shell import shell_hessian
from meshes import box, icosphere, open_grid

MESHES = {"sphere": lambda: icosphere(1), "creased box": lambda: box(1), "open grid": lambda: open_grid(5, 4)}


# ----------------------------------------------------------------------------- independent nonlinear energy
def interior_flaps(faces):
    """(E, 4) rows (i, j, k, l): triangles (i, j, k) and (j, i, l) share the interior edge i -> j."""
    opposite = {}
    for a, b, c in faces:
        opposite[(a, b)], opposite[(b, c)], opposite[(c, a)] = c, a, b
    return np.array([(i, j, k, opposite[(j, i)]) for (i, j), k in opposite.items() if i < j and (j, i) in opposite])


def first_fundamental_forms(x, faces):
    """(..., f, 2, 2) Gram matrices of the edge vectors (x1 - x0, x2 - x0) of every triangle."""
    e = np.stack([x[..., faces[:, 1], :] - x[..., faces[:, 0], :], x[..., faces[:, 2], :] - x[..., faces[:, 0], :]], -1)
    return np.swapaxes(e, -1, -2) @ e


def dihedral_angles(x, flaps):
    i, j, k, l = (x[..., flaps[:, c], :] for c in range(4))
    n1, n2 = np.cross(j - i, k - i), np.cross(i - j, l - j)
    n1 = n1 / np.linalg.norm(n1, axis=-1, keepdims=True)
    n2 = n2 / np.linalg.norm(n2, axis=-1, keepdims=True)
    axis = (j - i) / np.linalg.norm(j - i, axis=-1, keepdims=True)
    return np.arctan2(np.sum(np.cross(n1, n2) * axis, -1), np.sum(n1 * n2, -1))


class ShellEnergy:
    """W[phi] = sum_t a_t W(A_t) + bending_weight sum_e 3 l_e^2 / (a_t + a_t') (theta_e - theta_e[phi])^2.

    ``log_coefficient`` defaults to the corrected mu/2 + lam/4; the paper's misprint is mu + lam/2.
    Evaluated on batches of deformed positions (..., n, 3).
    """

    def __init__(self, vertices, faces, bending_weight, mu=1.0, lam=1.0, log_coefficient=None):
        self.x0, self.faces, self.bending_weight, self.mu, self.lam = vertices, faces, bending_weight, mu, lam
        self.log_coefficient = mu / 2 + lam / 4 if log_coefficient is None else log_coefficient
        self.g0_inv = np.linalg.inv(first_fundamental_forms(vertices, faces))
        self.areas = 0.5 * np.sqrt(np.linalg.det(first_fundamental_forms(vertices, faces)))
        self.flaps = interior_flaps(faces)
        fl = self.flaps
        tri_area = lambda a, b, c: 0.5 * np.linalg.norm(np.cross(vertices[b] - vertices[a], vertices[c] - vertices[a]), axis=1)
        length2 = np.sum((vertices[fl[:, 1]] - vertices[fl[:, 0]]) ** 2, axis=1)
        self.edge_weights = 3 * length2 / (tri_area(fl[:, 0], fl[:, 1], fl[:, 2]) + tri_area(fl[:, 1], fl[:, 0], fl[:, 3]))
        self.theta0 = dihedral_angles(vertices, fl)

    def __call__(self, x):
        a = self.g0_inv @ first_fundamental_forms(x, self.faces)
        trace, det = a[..., 0, 0] + a[..., 1, 1], a[..., 0, 0] * a[..., 1, 1] - a[..., 0, 1] * a[..., 1, 0]
        mu, lam = self.mu, self.lam
        density = mu / 2 * trace + lam / 4 * det - self.log_coefficient * np.log(det) - mu - lam / 4
        membrane = np.sum(self.areas * density, -1)
        bending = np.sum(self.edge_weights * (dihedral_angles(x, self.flaps) - self.theta0) ** 2, -1)
        return membrane + self.bending_weight * bending


def dof_steps(n, h):
    """(3n, n, 3) displacements of size h, one per dof in block order [x_0..x_{n-1}, y_0.., z_0..]."""
    steps = np.zeros((3 * n, n, 3))
    dofs = np.arange(3 * n)
    steps[dofs, dofs % n, dofs // n] = h
    return steps


def fd_gradient(energy, h=1e-6):
    steps = dof_steps(len(energy.x0), h)
    return (energy(energy.x0 + steps) - energy(energy.x0 - steps)) / (2 * h)


def fd_hessian(energy, h=1e-4):
    """Central second differences of the energy, (E(++) - E(+-) - E(-+) + E(--)) / 4h^2, on every dof pair a <= b."""
    steps = dof_steps(len(energy.x0), h)
    hessian = np.zeros((len(steps),) * 2)
    for a, step in enumerate(steps):
        plus, minus, later = energy.x0 + step, energy.x0 - step, steps[a:]
        hessian[a, a:] = (energy(plus + later) - energy(plus - later) - energy(minus + later) + energy(minus - later)) / (4 * h * h)
    return np.triu(hessian, 1).T + hessian


def rigid_motions(vertices):
    """(3n, 6) translations and infinitesimal rotations in block dof order."""
    n = len(vertices)
    fields = [np.tile(np.eye(3)[c], (n, 1)) for c in range(3)]
    fields += [np.cross(np.eye(3)[c], vertices) for c in range(3)]
    return np.stack([f.T.ravel() for f in fields], 1)


# ----------------------------------------------------------------------------- tests
@pytest.fixture(scope="module", params=list(MESHES))
def mesh(request):
    return MESHES[request.param]()


@pytest.mark.slow
def test_membrane_hessian_matches_finite_differences(mesh):
    mu, lam = 0.7, 1.9  # distinct so that a swapped or mis-scaled Lame term shows
    expected = fd_hessian(ShellEnergy(mesh.vertices, mesh.faces, 0.0, mu, lam))
    actual = shell_hessian(mesh.vertices, mesh.faces, bending_weight=0.0, mu=mu, lam=lam).toarray()
    np.testing.assert_allclose(actual, expected, atol=1e-6 * np.abs(expected).max())


@pytest.mark.slow
def test_bending_hessian_matches_finite_differences(mesh):
    expected = fd_hessian(ShellEnergy(mesh.vertices, mesh.faces, 1.0, mu=0.0, lam=0.0))
    actual = shell_hessian(mesh.vertices, mesh.faces, bending_weight=1.0, mu=0.0, lam=0.0).toarray()
    np.testing.assert_allclose(actual, expected, atol=1e-6 * np.abs(expected).max())


@pytest.mark.slow
def test_full_hessian_matches_finite_differences(mesh):
    expected = fd_hessian(ShellEnergy(mesh.vertices, mesh.faces, 0.05))
    actual = shell_hessian(mesh.vertices, mesh.faces, bending_weight=0.05).toarray()
    np.testing.assert_allclose(actual, expected, atol=1e-6 * np.abs(expected).max())


def test_corrected_energy_is_stationary_at_identity(mesh):
    energy = ShellEnergy(mesh.vertices, mesh.faces, 1e-2)
    assert abs(energy(mesh.vertices)) < 1e-12
    assert np.abs(fd_gradient(energy)).max() < 1e-7


def test_papers_misprinted_log_term_is_not_stationary(mesh):
    """With -(mu + lam/2) log det A the gradient at the identity is -(mu/2 + lam/4) tr dA, far from zero."""
    misprint = ShellEnergy(mesh.vertices, mesh.faces, 1e-2, log_coefficient=1.0 + 1.0 / 2)
    assert np.abs(fd_gradient(misprint)).max() > 1e-2


def test_hessian_is_symmetric_csr_in_block_dof_order(mesh):
    h = shell_hessian(mesh.vertices, mesh.faces)
    assert isinstance(h, sp.csr_matrix) and h.shape == (3 * mesh.n_vertices,) * 2
    assert abs(h - h.T).max() <= 1e-14 * abs(h).max()


@pytest.mark.parametrize("make", [lambda: icosphere(2), lambda: box(2), lambda: open_grid(8, 7)])
def test_positive_semidefinite_with_exactly_the_rigid_motions_as_kernel(make):
    m = make()
    h = shell_hessian(m.vertices, m.faces, bending_weight=1e-4)
    eig = np.linalg.eigvalsh(h.toarray())
    assert eig[0] >= -1e-12 * eig[-1]
    assert np.count_nonzero(eig <= 1e-9 * eig[-1]) == 6
    rigid = rigid_motions(m.vertices)
    assert np.abs(h @ rigid).max() <= 1e-11 * abs(h).max()


def test_flat_mesh_without_bending_has_a_large_kernel():
    """Sanity check of the kernel count above: a flat sheet bends freely when bending_weight = 0."""
    m = open_grid(5, 4, bump=0.0)
    eig = np.linalg.eigvalsh(shell_hessian(m.vertices, m.faces, bending_weight=0.0).toarray())
    assert np.count_nonzero(eig <= 1e-9 * eig[-1]) > 6


@pytest.mark.parametrize("s", [0.3, 2.5])
def test_eigenvalues_scale_as_inverse_square_of_mesh_size(s):
    m = box(1)
    mass = np.tile(m.mass(), 3)
    base = sla.eigh(shell_hessian(m.vertices, m.faces, 1e-2).toarray(), np.diag(mass), eigvals_only=True)
    big = m.scaled(s)
    scaled = sla.eigh(
        shell_hessian(big.vertices, big.faces, 1e-2 * s**2).toarray(), np.diag(s**2 * mass), eigvals_only=True
    )
    np.testing.assert_allclose(scaled[6:], base[6:] / s**2, rtol=1e-9)
