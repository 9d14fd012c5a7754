"""pyFM's ``zoomout_refine`` wrapped as a refiner: the external reference for LB ZoomOut."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from elastic_bench.core import fmap as fm
from elastic_bench.core.basis import Basis, BasisError
from elastic_bench.core.correspondence import Correspondence
from elastic_bench.core.validation import check_bases
from elastic_bench.methods.refine.common import start_vertex_map, usable_start_fmap, start_k


@dataclass(frozen=True)
class PyFMZoomOut:
    """pyFM's ``zoomout_refine`` as an external reference (orthonormal scalar bases, i.e. LB, only).

    pyFM's FM_12 maps functions from its mesh1 to its mesh2 with p2p_21 from mesh2 to mesh1, so our
    target S2 is pyFM's mesh1 and our source S1 its mesh2; then its FM_12 is our C12 (k1 x k2)."""

    k_min: int | None = None  # None: the start's size (start_k)
    k_max: int = 150
    step: int = 1
    orthonormal_tol: float = 1e-6
    basis_kinds = ("lb",)  # checked against the stage's basis before any work

    def __post_init__(self):
        self._check_sizes(self.k_min)

    def _check_sizes(self, k_min: int | None) -> None:
        if self.step < 1 or (k_min is not None and (not 1 <= k_min <= self.k_max or (self.k_max - k_min) % self.step)):
            raise ValueError(
                f"PyFMZoomOut needs 1 <= k_min <= k_max with k_max - k_min a multiple of step, "
                f"got k_min={k_min}, k_max={self.k_max}, step={self.step}"
            )

    @property
    def basis_k(self) -> int:
        return self.k_max

    def __call__(self, start: Correspondence, basis1: Basis, basis2: Basis) -> Correspondence:
        from pyFM.refine.zoomout import zoomout_refine

        check_bases(basis1, basis2, self.k_max, "PyFMZoomOut", BasisError)
        for label, basis in (("source", basis1), ("target", basis2)):
            deviation = np.abs(basis.gram(self.k_max) - np.eye(self.k_max)).max()
            if basis.n_channels != 1 or deviation > self.orthonormal_tol:
                raise BasisError(
                    f"PyFMZoomOut needs an orthonormal scalar basis (LB); the {label} {basis.kind} basis has "
                    f"{basis.n_channels} channel(s) and deviates from orthonormality by {deviation:.2g}"
                )
        phi1, phi2 = basis1.functions[:, 0, : self.k_max], basis2.functions[:, 0, : self.k_max]
        t0 = time.perf_counter()
        k_min = start_k(self.k_min, start)
        self._check_sizes(k_min)
        if usable_start_fmap(start, basis1, k_min):
            fmap = np.asarray(start.fmap, dtype=float)
        else:
            fmap = fm.orthonormal_fmap_from_vertex_map(start_vertex_map(start, basis1, basis2), basis1, basis2, k_min)
        nit = (self.k_max - k_min) // self.step
        fmap, p2p = zoomout_refine(fmap, phi2, phi1, nit=nit, step=self.step, A2=basis1.mass, return_p2p=True)
        history = [{"step": "pyfm_zoomout", "k": self.k_max, "seconds": time.perf_counter() - t0, "final": True}]
        return Correspondence(np.asarray(p2p, np.int64), fmap, basis1.tag, history)


# ----------------------------------------------------------------------------------- hybrid LB + elastic
