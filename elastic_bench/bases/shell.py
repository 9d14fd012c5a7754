"""Hessian of the discrete shell energy at the identity (paper Sec. 2, DESIGN.md sec. 3).

W[phi] = W_mem[phi] + bending_weight * W_bend[phi] with

* membrane ``W_mem = sum_t a_t W(A_t)``, ``A_t = G_t^{-1} G_t[phi]`` and the *corrected* density
  ``W(A) = mu/2 tr A + lam/4 det A - (mu/2 + lam/4) log det A - mu - lam/4`` (the paper prints
  ``-(mu + lam/2) log det A``, which is not stationary at A = I);
* bending ``W_bend = sum_e 3 l_e^2 / (a_t + a_t') (theta_e - theta_e[phi])^2`` over interior edges.

Both gradients vanish at phi = id, so the Hessian there is exact in closed form. Expanding
``W(I + B) = mu/4 tr B^2 + lam/8 (tr B)^2 + O(B^3)`` with ``B = 2 eps`` (eps the tangential strain in an
orthonormal frame of the triangle) gives the membrane Hessian of ``sum_t a_t (mu |eps|^2 + lam/2 (tr eps)^2)``,
i.e. twice its bilinear (Navier-Lame) form; the bending Hessian is ``2 sum_e w_e grad theta_e grad theta_e^T``.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from elastic_bench.core.mesh import Mesh


def _dof_index(vertex_ids: np.ndarray, n: int) -> np.ndarray:
    """(..., 3, m) dof indices ``coord * n + vertex`` of the m vertices in ``vertex_ids`` (..., m)."""
    return vertex_ids[..., None, :] + n * np.arange(3)[:, None]


def membrane_blocks(vertices: np.ndarray, faces: np.ndarray, mu: float, lam: float) -> np.ndarray:
    """(f, 3, 3, 3, 3) per-triangle Hessian blocks ``H[t, a, i, b, j]`` (coord a of corner i, coord b of corner j).

    With barycentric gradients g_i and tangent projector P = I - n n^T of triangle t:
    ``H_ij = a_t (mu ((g_i . g_j) P + g_j g_i^T) + lam g_i g_j^T)``.
    """
    x = vertices[faces]  # (f, 3 corners, 3)
    cross = np.cross(x[:, 1] - x[:, 0], x[:, 2] - x[:, 0])
    double_area = np.linalg.norm(cross, axis=1)
    normal = cross / double_area[:, None]
    opposite_edges = x[:, [2, 0, 1]] - x[:, [1, 2, 0]]  # edge opposite corner i, counter-clockwise
    grads = np.cross(normal[:, None, :], opposite_edges) / double_area[:, None, None]  # (f, 3 corners, 3)
    area = 0.5 * double_area
    proj = np.eye(3) - normal[:, :, None] * normal[:, None, :]
    dots = np.einsum("tic,tjc->tij", grads, grads)
    blocks = mu * dots[:, None, :, None, :] * proj[:, :, None, :, None]  # (f, a, i, b, j)
    blocks += mu * np.einsum("tja,tib->taibj", grads, grads)
    blocks += lam * np.einsum("tia,tjb->taibj", grads, grads)
    return blocks * area[:, None, None, None, None]


def dihedral_angle_gradients(vertices: np.ndarray, flap_vertices: np.ndarray) -> np.ndarray:
    """(E, 3, 4) gradient of the dihedral angle of each flap w.r.t. its vertices (i, j, k, l).

    ``flap_vertices[e] = (i, j, k, l)``: triangles (i, j, k) and (j, i, l) share the edge i -> j. The angle is
    ``atan2((n1 x n2) . e/|e|, n1 . n2)``; its gradient is ``-|e| n1 / (2 a1)`` at k, ``-|e| n2 / (2 a2)`` at l,
    and at the edge vertices the lever-weighted combination that makes it translation and rotation invariant.
    """
    xi, xj, xk, xl = (vertices[flap_vertices[:, c]] for c in range(4))
    e = xj - xi
    len2 = np.einsum("ec,ec->e", e, e)
    c1 = np.cross(e, xk - xi)  # |c1| = 2 a1, along n1
    c2 = np.cross(-e, xl - xj)  # |c2| = 2 a2, along n2
    length = np.sqrt(len2)[:, None]
    gk = -length * c1 / np.einsum("ec,ec->e", c1, c1)[:, None]
    gl = -length * c2 / np.einsum("ec,ec->e", c2, c2)[:, None]
    sk = (np.einsum("ec,ec->e", xk - xi, e) / len2)[:, None]  # projection of k on the edge line
    sl = (np.einsum("ec,ec->e", xl - xi, e) / len2)[:, None]
    gi = -(1.0 - sk) * gk - (1.0 - sl) * gl
    gj = -sk * gk - sl * gl
    return np.stack([gi, gj, gk, gl], axis=2)


def bending_weights(vertices: np.ndarray, face_areas: np.ndarray, flap_edges: np.ndarray, flap_faces: np.ndarray) -> np.ndarray:
    """(E,) per-edge weights ``3 l_e^2 / (a_t + a_t')`` of the interior edges."""
    e = vertices[flap_edges[:, 1]] - vertices[flap_edges[:, 0]]
    return 3.0 * np.einsum("ec,ec->e", e, e) / face_areas[flap_faces].sum(axis=1)


def shell_hessian(vertices, faces, bending_weight: float = 1e-4, mu: float = 1.0, lam: float = 1.0) -> sp.csr_matrix:
    """Sparse symmetric (3n, 3n) Hessian at the identity of the discrete shell energy (membrane + bending_weight x
    bending), dof order [x_0..x_{n-1}, y_0..y_{n-1}, z_0..z_{n-1}]. Open meshes: bending over interior edges only.
    """
    mesh = Mesh(vertices, faces)
    v, f, n = mesh.vertices, mesh.faces, mesh.n_vertices
    mem = membrane_blocks(v, f, mu, lam)  # (f, a, i, b, j)
    dofs = _dof_index(f, n)  # (f, 3, 3): [t, a, i]
    rows = [np.broadcast_to(dofs[:, :, :, None, None], mem.shape).ravel()]
    cols = [np.broadcast_to(dofs[:, None, None, :, :], mem.shape).ravel()]
    vals = [mem.ravel()]
    flaps = mesh.edge_flaps
    if bending_weight != 0 and len(flaps.edges):
        flap_vertices = np.concatenate([flaps.edges, flaps.opposite], axis=1)
        grad = dihedral_angle_gradients(v, flap_vertices).reshape(-1, 12)
        weight = 2.0 * bending_weight * bending_weights(v, mesh.face_areas, flaps.edges, flaps.faces)
        bend_dofs = _dof_index(flap_vertices, n).reshape(-1, 12)
        rows.append(np.broadcast_to(bend_dofs[:, :, None], (len(grad), 12, 12)).ravel())
        cols.append(np.broadcast_to(bend_dofs[:, None, :], (len(grad), 12, 12)).ravel())
        vals.append((weight[:, None, None] * grad[:, :, None] * grad[:, None, :]).ravel())
    size = 3 * n
    return sp.coo_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(size, size)
    ).tocsr()
