"""Learned per-vertex features: a DiffusionNet feature extractor (forward pass only) that loads pretrained
state dicts (Sharp, Attaiki, Crane, Ovsjanikov, *DiffusionNet: Discretization Agnostic Learning on
Surfaces*, ToG 2022), written from the paper.

PyTorch is an optional extra (``pip install -e ".[learned]"``). :mod:`operators` and :mod:`features` are
numpy only; :mod:`weights` and :mod:`diffusionnet` import torch inside their functions (every module imports
without it), and only the initializer ``init=learned_features`` (``elastic_bench/methods/init/learned_features.py``)
calls them. Nothing else of the package touches torch.
"""
