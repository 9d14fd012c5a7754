"""The BCICP dataset's own initial functional maps: WKS descriptors with Ren et al. 2018's orientation term.

The published ``WKSini_direct`` / ``WKSini_symm`` maps of the BCICP collections (FAUST, TOSCA) come from
Ren, Poulenard, Wonka and Ovsjanikov, "Continuous and orientation-preserving correspondences via
functional maps" (SIGGRAPH Asia 2018), Sec. 4 and 7. Written here from that paper and the parameter
values of its public release (README and example scripts; values only):

* **Descriptors** (:func:`projected_wks`): the wave kernel signature at ``n_energies`` log-energies
  (Aubry et al. 2011; sigma = 7 (e_max - e_min) / n_energies, two sigmas trimmed at each end),
  evaluated through the basis, i.e. its projection onto the first k eigenfunctions; every
  ``energy_step``-th energy is kept and each descriptor is scaled to unit L2 norm.
* **Energy** over C (maps functions on the domain to functions on the codomain, k x k):

      E(C) = a/2 ||C F - G||^2 + b/2 sum_i ||Y_i C - C X_i||^2 + c/2 sum_ij D_ij C_ij^2
             + alpha/2 sum_i ||C O_i -/+ P_i C||^2

  with F, G the descriptors' coefficients, X_i, Y_i their multiplication operators (Nogneng and
  Ovsjanikov 2017), D the eigenvalue penalty (D_ij = (mu_i - lambda_j)^2, each spectrum rescaled to the
  other's sum as the release does, D normalized by ||D||_F^2), and O_i, P_i the orientation operators g -> <n x grad f_i / |grad f_i|, grad g>
  (:func:`orientation_operator`): "-" preserves orientation (``direct``), "+" reverses it
  (``symmetric``). alpha = beta E_0(I) / E_orient(I), E_0 the first three terms: both sides weigh the
  same at C = I (beta / E_orient(I) where E_0(I) vanishes, as for an exact copy).
* **Constraint:** the first column is fixed to the constant-to-constant map (sign of the first
  eigenfunctions, sqrt of the area ratio). E is quadratic, so the minimizer is the solution of a
  linear system, solved here by conjugate gradients to a relative residual of 1e-10 (the release
  runs a projected quasi-Newton method; both reach the same unique minimizer when it converges).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import LinearOperator, cg

MODES = ("direct", "symmetric")


def projected_wks(functions: np.ndarray, eigenvalues: np.ndarray, mass: np.ndarray, n_energies: int) -> np.ndarray:
    """(n, n_energies) wave kernel signature projected onto the k eigenfunctions ``functions`` (n, k)."""
    log_ev = np.log(np.maximum(np.abs(eigenvalues), np.finfo(float).tiny))
    e_min, e_max = log_ev[1], log_ev[-1]
    sigma = 7.0 * (e_max - e_min) / n_energies
    energies = np.linspace(e_min + 2 * sigma, e_max - 2 * sigma, n_energies)
    filters = np.exp(-((log_ev[:, None] - energies[None, :]) ** 2) / (2 * sigma ** 2))
    squares = functions.T @ (mass[:, None] * functions ** 2)          # <phi_m, phi_i^2>
    return functions @ (squares @ filters)


def descriptors(functions, eigenvalues, mass, n_energies: int, energy_step: int) -> np.ndarray:
    """Every ``energy_step``-th projected WKS descriptor, each of unit L2 norm."""
    wks = projected_wks(functions, eigenvalues, mass, n_energies)[:, ::energy_step]
    return wks / np.sqrt(mass @ wks ** 2)


def vector_field_operator(mesh, field: np.ndarray) -> sp.csr_matrix:
    """(n, n) weak form W of g -> <V, grad g> for a per-face field V (f, 3): W_ij = sum over the faces of
    i and j of <V, n x e_j> / 6, with e_j the face's edge opposite j (counter-clockwise)."""
    f, normals = mesh.faces, mesh.face_normals
    coef = np.stack([np.einsum("ij,ij->i", np.cross(normals, e), field) / 6.0 for e in _opposite_edges(mesh)], axis=1)
    rows = np.repeat(f, 3, axis=1).ravel()          # (i, i, i, j, j, j, k, k, k) per face
    cols = np.tile(f, (1, 3)).ravel()               # (i, j, k, i, j, k, ...)
    vals = np.tile(coef, (1, 3)).ravel()
    n = mesh.n_vertices
    return sp.csr_matrix((vals, (rows, cols)), shape=(n, n))


def face_gradient(mesh, values: np.ndarray) -> np.ndarray:
    """(f, 3) gradient of a piecewise-linear function on each triangle."""
    f, normals = mesh.faces, mesh.face_normals
    grad = sum(values[f[:, c], None] * np.cross(normals, e) for c, e in enumerate(_opposite_edges(mesh)))
    return grad / (2.0 * mesh.face_areas)[:, None]


def _opposite_edges(mesh) -> list[np.ndarray]:
    """Per face, the edge opposite each corner, oriented counter-clockwise about the face normal: (f, 3) x 3."""
    v, f = mesh.vertices, mesh.faces
    return [v[f[:, 2]] - v[f[:, 1]], v[f[:, 0]] - v[f[:, 2]], v[f[:, 1]] - v[f[:, 0]]]


def orientation_operator(mesh, functions: np.ndarray, mass: np.ndarray, descriptor: np.ndarray) -> np.ndarray:
    """(k, k) reduced orientation operator of one descriptor f: Phi^T A M^-1 W(n x grad f / |grad f|) Phi,
    with M the barycentric lumped mass (the operator's own) and A the basis's mass."""
    grad = face_gradient(mesh, descriptor)
    grad /= np.linalg.norm(grad, axis=1, keepdims=True) + np.finfo(float).eps
    op = vector_field_operator(mesh, np.cross(mesh.face_normals, grad))
    weights = mass / mesh.mass("barycentric")
    return functions.T @ (weights[:, None] * (op @ functions))


def multiplication_operator(functions: np.ndarray, mass: np.ndarray, descriptor: np.ndarray) -> np.ndarray:
    """(k, k) reduced operator of pointwise multiplication by a descriptor: Phi^T A diag(f) Phi."""
    return functions.T @ ((mass * descriptor)[:, None] * functions)


class OrientedEnergy:
    """The quadratic energy E(C) of the module docstring for C: domain -> codomain, with its gradient."""

    def __init__(self, domain: dict, codomain: dict, mode: str, a: float, b: float, c: float, beta: float):
        if mode not in MODES:
            raise ValueError(f"orientation mode must be one of {MODES}, got {mode!r}")
        self.F, self.G = domain["coefficients"], codomain["coefficients"]
        self.X, self.Y = domain["multiplication"], codomain["multiplication"]
        self.O, self.P = domain["orientation"], codomain["orientation"]
        self.sign = -1.0 if mode == "direct" else 1.0
        ev_dom, ev_cod = domain["eigenvalues"], codomain["eigenvalues"]
        penalty = (ev_cod[:, None] * ev_dom.sum() / ev_cod.sum() - ev_dom[None, :] * ev_cod.sum() / ev_dom.sum()) ** 2
        self.D = penalty / np.sum(penalty ** 2)
        self.a, self.b, self.c = a, b, c
        eye = np.eye(self.G.shape[0], self.F.shape[0])
        base, orient = self.base_energy(eye), self.orient_energy(eye)
        # an isometric copy satisfies the other terms at C = I exactly: the release then scales to 1 instead
        self.alpha = beta * (base if base > 1e-12 * orient else 1.0) / orient

    def base_energy(self, C) -> float:
        e = 0.5 * self.a * np.sum((C @ self.F - self.G) ** 2)
        e += 0.5 * self.b * sum(np.sum((Y @ C - C @ X) ** 2) for X, Y in zip(self.X, self.Y))
        return e + 0.5 * self.c * np.sum(self.D * C ** 2)

    def orient_energy(self, C) -> float:
        return 0.5 * sum(np.sum((C @ O + self.sign * P @ C) ** 2) for O, P in zip(self.O, self.P))

    def energy(self, C) -> float:
        return self.base_energy(C) + self.alpha * self.orient_energy(C)

    def gradient(self, C) -> np.ndarray:
        g = self.a * (C @ self.F - self.G) @ self.F.T
        for X, Y in zip(self.X, self.Y):
            r = Y @ C - C @ X
            g += self.b * (Y.T @ r - r @ X.T)
        g += self.c * self.D * C
        for O, P in zip(self.O, self.P):
            r = C @ O + self.sign * P @ C
            g += self.alpha * (r @ O.T + self.sign * P.T @ r)
        return g


def minimize(energy: OrientedEnergy, first_column: np.ndarray, rtol: float = 1e-10) -> np.ndarray:
    """The minimizer of the quadratic ``energy`` with C[:, 0] = ``first_column`` (conjugate gradients)."""
    rows, cols = energy.G.shape[0], energy.F.shape[0]
    fixed = np.zeros((rows, cols))
    fixed[:, 0] = first_column
    offset = energy.gradient(np.zeros((rows, cols)))

    def hessian(x):
        C = np.zeros((rows, cols))
        C[:, 1:] = x.reshape(rows, cols - 1)
        return (energy.gradient(C) - offset)[:, 1:].ravel()

    rhs = -energy.gradient(fixed)[:, 1:].ravel()
    op = LinearOperator((rhs.size, rhs.size), matvec=hessian, dtype=float)
    x, info = cg(op, rhs, rtol=rtol, atol=0.0, maxiter=20 * rhs.size)
    if info != 0:
        raise RuntimeError(f"the orientation-aware functional map did not converge (conjugate gradients, info={info})")
    fixed[:, 1:] = x.reshape(rows, cols - 1)
    return fixed


def shape_terms(mesh, functions: np.ndarray, eigenvalues: np.ndarray, mass: np.ndarray, n_energies: int,
                energy_step: int) -> dict:
    """One shape's reduced quantities: descriptor coefficients, multiplication and orientation operators."""
    desc = descriptors(functions, eigenvalues, mass, n_energies, energy_step)
    return {
        "coefficients": functions.T @ (mass[:, None] * desc),
        "multiplication": [multiplication_operator(functions, mass, d) for d in desc.T],
        "orientation": [orientation_operator(mesh, functions, mass, d) for d in desc.T],
        "eigenvalues": np.asarray(eigenvalues, dtype=float),
    }


def oriented_energy(domain_mesh, domain: tuple, codomain_mesh, codomain: tuple, mode: str = "direct",
                    n_energies: int = 100, energy_step: int = 20, a: float = 0.1, b: float = 1.0, c: float = 0.1,
                    beta: float = 0.1) -> tuple[OrientedEnergy, np.ndarray]:
    """The energy over maps from functions on ``domain_mesh`` to functions on ``codomain_mesh`` and the
    fixed first column; each of ``domain`` / ``codomain`` is (functions (n, k), eigenvalues (k,), mass (n,))
    of an LB basis."""
    dom = shape_terms(domain_mesh, *domain, n_energies, energy_step)
    cod = shape_terms(codomain_mesh, *codomain, n_energies, energy_step)
    first = np.zeros(codomain[0].shape[1])
    first[0] = np.sign(domain[0][0, 0] * codomain[0][0, 0]) * np.sqrt(codomain[2].sum() / domain[2].sum())
    return OrientedEnergy(dom, cod, mode, a, b, c, beta), first
