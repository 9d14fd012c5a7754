"""The identity functional map of size k as a start."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from elastic_bench.core.basis import Basis, BasisError
from elastic_bench.core.correspondence import Correspondence, PairInputs
from elastic_bench.core.validation import check_k
from elastic_bench.methods.init.common import correspondence_from_fmap, check_positive_k


@dataclass(frozen=True)
class IdentityInit:
    """The identity functional map of size k and its vertex map."""

    k: int = 5
    regularized: bool = True
    needs = ()

    def __post_init__(self):
        check_positive_k(self.k, "IdentityInit")

    @property
    def basis_k(self) -> int:
        return self.k

    def __call__(self, pair: PairInputs, basis1: Basis, basis2: Basis) -> Correspondence:
        t0 = time.perf_counter()
        check_k(self.k, basis1, basis2, "IdentityInit", BasisError)
        return correspondence_from_fmap(np.eye(self.k), basis1, basis2, self.regularized, "identity", t0)


