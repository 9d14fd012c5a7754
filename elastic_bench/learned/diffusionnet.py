"""The DiffusionNet forward pass (Sharp et al., ToG 2022, Sec. 3), written from the paper: a linear layer
to the width W, then blocks of

- *learned diffusion*: each channel diffused for its own learned time t_c >= 0 (clamped away from 0),
  in the spectral basis, ``x_c <- Phi (exp(-lambda t_c) * Phi^T M x_c)``;
- *spatial gradient features*: the gradient of each diffused channel at each vertex as a complex number
  b in the vertex's tangent frame, a learned complex-linear map w = (A_re + i A_im) b mixing channels,
  and the rotation-invariant ``tanh(Re(conj(b) w))`` per channel;
- *per-vertex MLP* (ReLU between its linear layers) of [x, diffused x, gradient features] (3W -> W),
  added to the block's input (residual);

and a last linear layer to C_out. Dropout is a training device and has no place in this forward pass.

PyTorch (the ``learned`` extra) is imported by the functions, not by the module, so that the package imports
without it.
"""

from __future__ import annotations

import numpy as np

from elastic_bench.learned.features import ShapeInputs
from elastic_bench.learned.weights import Block, Weights

MIN_TIME = 1e-8


def _sparse(matrix) -> "torch.Tensor":
    import torch

    coo = matrix.tocoo()
    indices = torch.from_numpy(np.vstack([coo.row, coo.col]).astype(np.int64))
    return torch.sparse_coo_tensor(indices, torch.from_numpy(coo.data.astype(np.float32)), coo.shape, check_invariants=False).coalesce()


class Operators:
    """One shape's operators as float32 torch tensors."""

    def __init__(self, shape: ShapeInputs):
        import torch

        self.mass = torch.from_numpy(shape.mass.astype(np.float32))
        self.eigenvalues = torch.from_numpy(shape.eigenvalues.astype(np.float32))
        self.eigenvectors = torch.from_numpy(shape.eigenvectors.astype(np.float32))
        self.grad_x = _sparse(shape.gradient.real)
        self.grad_y = _sparse(shape.gradient.imag)


def diffuse(x: "torch.Tensor", times: "torch.Tensor", ops: Operators) -> "torch.Tensor":
    import torch

    coefficients = ops.eigenvectors.T @ (x * ops.mass[:, None])
    decay = torch.exp(-ops.eigenvalues[:, None] * torch.clamp(times, min=MIN_TIME)[None, :])
    return ops.eigenvectors @ (decay * coefficients)


def gradient_features(x: "torch.Tensor", block: Block, ops: Operators) -> "torch.Tensor":
    import torch

    bx, by = torch.sparse.mm(ops.grad_x, x), torch.sparse.mm(ops.grad_y, x)
    # w = (A_re + i A_im)(bx + i by), channel mixing on the right as in a linear layer.
    wx = bx @ block.a_re.T - by @ block.a_im.T
    wy = by @ block.a_re.T + bx @ block.a_im.T
    return torch.tanh(bx * wx + by * wy)


def mlp(x: "torch.Tensor", layers: list) -> "torch.Tensor":
    import torch.nn.functional as F

    for index, (weight, bias) in enumerate(layers):
        x = F.linear(x, weight, bias)
        if index < len(layers) - 1:
            x = F.relu(x)
    return x


def forward(weights: Weights, descriptor: np.ndarray, ops: Operators) -> "torch.Tensor":
    """(n, C_out) features of one shape from its (n, C_in) descriptor."""
    import torch
    import torch.nn.functional as F

    if descriptor.shape[1] != weights.c_in:
        raise ValueError(f"{weights.source}: the network reads {weights.c_in} input channels, the descriptor has "
                         f"{descriptor.shape[1]}")
    x = F.linear(torch.from_numpy(descriptor.astype(np.float32)), *weights.first)
    for block in weights.blocks:
        diffused = diffuse(x, block.diffusion_time, ops)
        x = x + mlp(torch.cat([x, diffused, gradient_features(diffused, block, ops)], dim=1), block.mlp)
    return F.linear(x, *weights.last)


def features(weights: Weights, shape: ShapeInputs) -> np.ndarray:
    """(n, C_out) float64 features of ``shape`` (no gradients are recorded)."""
    import torch

    with torch.no_grad():
        return forward(weights, shape.descriptor, Operators(shape)).numpy().astype(np.float64)
