"""Spectral bases: Laplace-Beltrami and elastic (projected or vector-valued), all returning :class:`Basis`."""

from elastic_bench.core.basis import Basis, BasisError

__all__ = ["Basis", "BasisError"]
