"""The functional map aligning the basis functions at a pair's landmarks (Eq. 15) as a start."""

from __future__ import annotations

import time
from dataclasses import dataclass


from elastic_bench.core import fmap as fm
from elastic_bench.core.basis import Basis, BasisError
from elastic_bench.core.correspondence import Correspondence, PairInputs
from elastic_bench.core.validation import check_k
from elastic_bench.methods.init.common import InitializerError, correspondence_from_fmap, check_positive_k, pair_landmarks


@dataclass(frozen=True)
class LandmarkInit:
    """k x k functional map aligning the basis functions at the pair's landmarks (Eq. 15), and its
    vertex map (Eq. 13 if ``regularized`` else Eq. 16).

    ``align``: ``"values"`` aligns the basis functions' values at the landmarks (Eq. 15 as printed);
    ``"deltas"`` aligns the landmarks' delta functions as the bases represent them, which is what the
    regularized vertex map (Eq. 13) compares: the map then sends each landmark to its partner whenever
    the k x k system can hold exactly, in a non-orthogonal basis too (see :func:`fmap.landmark_fmap`).
    Both are the same for orthonormal bases (LB)."""

    k: int = 5
    regularized: bool = True
    align: str = "values"
    needs = ("landmarks",)  # pair annotations checked before any work (see elastic_bench.app.runner)

    def __post_init__(self):
        check_positive_k(self.k, "LandmarkInit")
        if self.align not in fm.LANDMARK_ALIGNMENTS:
            raise InitializerError(f"LandmarkInit: align must be one of {fm.LANDMARK_ALIGNMENTS}, got {self.align!r}")
        if self.align == "deltas" and not self.regularized:
            raise InitializerError("LandmarkInit: align='deltas' matches the regularized vertex map (Eq. 13); "
                                   "use regularized=true, or align='values' with Eq. 16")

    @property
    def basis_k(self) -> int:
        """Functions of its bases the stage uses (checked against the bases before any work)."""
        return self.k

    def __call__(self, pair: PairInputs, basis1: Basis, basis2: Basis) -> Correspondence:
        t0 = time.perf_counter()
        landmarks = pair_landmarks(pair, "LandmarkInit")
        check_k(self.k, basis1, basis2, "LandmarkInit", BasisError)
        fmap = fm.landmark_fmap(landmarks, basis1, basis2, self.k, self.align)
        return correspondence_from_fmap(fmap, basis1, basis2, self.regularized, "landmarks", t0)


