"""Pretrained DiffusionNet weights: a PyTorch ``state_dict`` read by name, its architecture inferred from
the names and shapes, every key checked before any shape is processed.

The layout (that of the authors' release; an optional ``feature_extractor.`` prefix, as in the shared
functional-correspondence weights):

    first_lin.weight (W, C_in), first_lin.bias (W,)
    block_<b>.diffusion.diffusion_time (W,)                          learned diffusion time per channel
    block_<b>.gradient_features.A_re.weight, .A_im.weight (W, W)     complex-linear map of the gradients
    block_<b>.mlp.miniMLP_mlp_layer_<l>.weight/.bias                 per-vertex MLP, 3W -> ... -> W
    last_lin.weight (C_out, W), last_lin.bias (C_out,)
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

PREFIX = "feature_extractor."
_BLOCK = re.compile(r"block_(\d+)\.")
_MLP = re.compile(r"block_(\d+)\.mlp\.miniMLP_mlp_layer_(\d+)\.weight$")


class WeightsError(ValueError):
    """A weights file that cannot be read, or a state dict that is not a DiffusionNet's (one line)."""


@dataclass(frozen=True)
class Architecture:
    c_in: int
    width: int
    c_out: int
    n_blocks: int
    mlp_layers: int  # linear layers per block


@dataclass(frozen=True)
class Block:
    diffusion_time: object  # torch tensors (W,), (W, W), (W, W), list of (weight, bias)
    a_re: object
    a_im: object
    mlp: list


@dataclass(frozen=True)
class Weights:
    architecture: Architecture
    first: tuple
    blocks: list
    last: tuple
    source: str

    @property
    def c_in(self) -> int:
        return self.architecture.c_in


def expected_keys(arch: Architecture) -> set[str]:
    keys = {"first_lin.weight", "first_lin.bias", "last_lin.weight", "last_lin.bias"}
    for b in range(arch.n_blocks):
        keys |= {f"block_{b}.diffusion.diffusion_time", f"block_{b}.gradient_features.A_re.weight",
                 f"block_{b}.gradient_features.A_im.weight"}
        keys |= {f"block_{b}.mlp.miniMLP_mlp_layer_{l:03d}.{p}" for l in range(arch.mlp_layers) for p in ("weight", "bias")}
    return keys


def _strip(state: dict) -> dict:
    if state and all(k.startswith(PREFIX) for k in state):
        return {k[len(PREFIX):]: v for k, v in state.items()}
    return dict(state)


def _shape(state: dict, key: str, where: str) -> tuple:
    if key not in state:
        raise WeightsError(f"{where}: state dict has no {key!r}")
    return tuple(state[key].shape)


def architecture(state: dict, where: str = "weights") -> Architecture:
    """The architecture a state dict (prefix stripped) describes; :class:`WeightsError` for missing,
    unexpected or mis-shaped entries."""
    width, c_in = (_shape(state, "first_lin.weight", where) + (None, None))[:2]
    if c_in is None:
        raise WeightsError(f"{where}: first_lin.weight should be a matrix")
    c_out = _shape(state, "last_lin.weight", where)[0]
    blocks = sorted({int(m.group(1)) for k in state if (m := _BLOCK.match(k))})
    if not blocks or blocks != list(range(len(blocks))):
        raise WeightsError(f"{where}: blocks should be numbered 0, 1, ..., got {blocks}")
    layers = sorted({int(m.group(2)) for k in state if (m := _MLP.match(k)) and m.group(1) == "0"})
    arch = Architecture(int(c_in), int(width), int(c_out), len(blocks), len(layers))
    have, want = set(state), expected_keys(arch)
    if have != want:
        missing, extra = sorted(want - have), sorted(have - want)
        raise WeightsError(f"{where}: not a DiffusionNet state dict of {arch.n_blocks} blocks: "
                           + "; ".join(p for p in (f"missing {missing[:3]}" if missing else "",
                                                   f"unexpected {extra[:3]}" if extra else "") if p))
    shapes = {"first_lin.bias": (width,), "last_lin.weight": (c_out, width), "last_lin.bias": (c_out,)}
    for b in range(arch.n_blocks):
        shapes[f"block_{b}.diffusion.diffusion_time"] = (width,)
        shapes[f"block_{b}.gradient_features.A_re.weight"] = shapes[f"block_{b}.gradient_features.A_im.weight"] = (width, width)
        fan_in = 3 * width
        for l in range(arch.mlp_layers):
            out = _shape(state, f"block_{b}.mlp.miniMLP_mlp_layer_{l:03d}.weight", where)[0]
            out = width if l == arch.mlp_layers - 1 else out
            shapes[f"block_{b}.mlp.miniMLP_mlp_layer_{l:03d}.weight"] = (out, fan_in)
            shapes[f"block_{b}.mlp.miniMLP_mlp_layer_{l:03d}.bias"] = (out,)
            fan_in = out
    for key, shape in shapes.items():
        if tuple(state[key].shape) != shape:
            raise WeightsError(f"{where}: {key} has shape {tuple(state[key].shape)}, expected {shape}")
    return arch


def from_state_dict(state: dict, source: str = "weights") -> Weights:
    """:class:`Weights` (float32 torch tensors) from a DiffusionNet state dict."""
    import torch

    if not isinstance(state, dict) or not all(isinstance(v, torch.Tensor) for v in state.values()):
        raise WeightsError(f"{source}: not a state dict (a mapping of names to tensors)")
    state = {k: v.detach().to(torch.float32) for k, v in _strip(state).items()}
    arch = architecture(state, source)
    blocks = []
    for b in range(arch.n_blocks):
        p = f"block_{b}."
        mlp = [(state[f"{p}mlp.miniMLP_mlp_layer_{l:03d}.weight"], state[f"{p}mlp.miniMLP_mlp_layer_{l:03d}.bias"])
               for l in range(arch.mlp_layers)]
        blocks.append(Block(state[p + "diffusion.diffusion_time"], state[p + "gradient_features.A_re.weight"],
                            state[p + "gradient_features.A_im.weight"], mlp))
    return Weights(arch, (state["first_lin.weight"], state["first_lin.bias"]), blocks,
                   (state["last_lin.weight"], state["last_lin.bias"]), source)


def load_weights(path) -> Weights:
    """Read and check a ``.pth`` state dict (tensors only: ``torch.load(weights_only=True)``)."""
    import torch

    path = Path(path)
    if not path.is_file():
        raise WeightsError(f"DiffusionNet weights not found: {path}")
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises many types for files that are not its archives
        raise WeightsError(f"{path}: could not be read as a PyTorch state dict ({type(exc).__name__})") from exc
    return from_state_dict(state, str(path))
