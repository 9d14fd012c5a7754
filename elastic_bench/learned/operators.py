"""The geometric operators DiffusionNet needs besides the LB eigenbasis: per-vertex tangent frames and the
spatial gradient, a complex (n, n) matrix whose row i gives the gradient at vertex i in its frame
(x + i y). Numpy only.

The gradient at vertex i is the least-squares fit of the differences along its outgoing edges,
``t_ij . g ~ f_j - f_i`` with ``t_ij`` the edge vector in the frame of i, with a small Tikhonov term
``ridge`` (DiffusionNet's is 1e-5 on unit-area shapes)."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from elastic_bench.core.mesh import Mesh

GRADIENT_RIDGE = 1e-5
NORMAL_EPS = 1e-6  # face normals are cross / (|cross| + NORMAL_EPS) on the unit-area shape, as in training


def vertex_normals(vertices: np.ndarray, faces: np.ndarray, eps: float = NORMAL_EPS) -> np.ndarray:
    """(n, 3) unit vertex normals: the sum of the adjacent faces' normals, each ``cross / (|cross| + eps)``
    (nearly uniform weights; the weights were trained with eps = 1e-6 on unit-area shapes, which turns the
    normal by up to 0.1 at vertices ringed by tiny triangles compared with exactly uniform weights)."""
    v = vertices[faces]
    cross = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    cross /= np.linalg.norm(cross, axis=1, keepdims=True) + eps
    acc = np.zeros_like(vertices)
    for c in range(3):
        np.add.at(acc, faces[:, c], cross)
    return acc / np.linalg.norm(acc, axis=1, keepdims=True)


def tangent_frames(vertices: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """(n, 3, 3) frames (X, Y, N): N the unit normal, X the x axis (or the y axis where the normal is within
    about 26 degrees of x) projected on the tangent plane and normalized, Y = N x X. The features built from
    them do not depend on this choice: each vertex's gradients turn with its frame, and the network's
    gradient features are invariant to a rotation of all of a vertex's gradients."""
    n = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    axis = np.where((np.abs(n[:, 0]) < 0.9)[:, None], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    x = axis - np.sum(axis * n, axis=1, keepdims=True) * n
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    return np.stack([x, np.cross(n, x), n], axis=1)


def gradient_operator(vertices: np.ndarray, edges: np.ndarray, frames: np.ndarray,
                      ridge: float = GRADIENT_RIDGE) -> sp.csr_matrix:
    """(n, n) complex sparse G with (G f)[i] = the gradient of f at i as x + i y in ``frames[i]``;
    ``edges``: (E, 2) undirected vertex pairs, each used in both directions."""
    n = vertices.shape[0]
    tail = np.concatenate([edges[:, 0], edges[:, 1]])
    head = np.concatenate([edges[:, 1], edges[:, 0]])
    keep = tail != head
    tail, head = tail[keep], head[keep]
    vec = vertices[head] - vertices[tail]
    t = np.stack([np.sum(vec * frames[tail, 0], axis=1), np.sum(vec * frames[tail, 1], axis=1)], axis=1)  # (E', 2)
    # Per vertex the 2 x 2 normal matrix sum_j t_ij t_ij^T + ridge I, inverted in closed form.
    a = np.bincount(tail, t[:, 0] * t[:, 0], n) + ridge
    b = np.bincount(tail, t[:, 0] * t[:, 1], n)
    d = np.bincount(tail, t[:, 1] * t[:, 1], n) + ridge
    det = a * d - b * b
    wx = (d[tail] * t[:, 0] - b[tail] * t[:, 1]) / det[tail]
    wy = (a[tail] * t[:, 1] - b[tail] * t[:, 0]) / det[tail]
    w = wx + 1j * wy
    rows = np.concatenate([tail, tail])
    cols = np.concatenate([head, tail])
    vals = np.concatenate([w, -w])
    return sp.coo_matrix((vals, (rows, cols)), shape=(n, n)).tocsr()


def mesh_gradient(mesh: Mesh, vertices: np.ndarray | None = None) -> sp.csr_matrix:
    """:func:`gradient_operator` of ``mesh`` in :func:`tangent_frames` of its :func:`vertex_normals`, at
    ``vertices`` (the mesh's own, or the same shape normalized to unit area, as the weights expect)."""
    v = mesh.vertices if vertices is None else vertices
    return gradient_operator(v, mesh.edges, tangent_frames(v, vertex_normals(v, mesh.faces)))
