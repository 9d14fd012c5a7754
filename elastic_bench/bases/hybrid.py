"""The hybrid LB + elastic basis (Bastian, Xie, Navab and Lähner, CVPR 2024): k_lb LB eigenfunctions
followed by k_el elastic eigenmodes of the same mesh, as one :class:`Basis` whose ``params["split"]``
says where the LB block ends.

The builder reuses the run's two builders (``bases.lb`` and ``bases.elastic``): :class:`BasisCache`
fetches each part under its own key (:attr:`HybridBasis.parts`) and joins them with :meth:`combine`, so
a hybrid run computes nothing that the LB and elastic runs have not cached already. Functional maps in
this basis are block-diagonal (``fmap.hybrid_*``, ``refiners.HybridZoomOut``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


from elastic_bench.core.basis import HYBRID_KIND as KIND, Basis, BasisError, combine_bases

@dataclass(frozen=True)
class HybridBasis:
    """Builder of the hybrid basis from an LB builder and an elastic builder (``conf/basis/hybrid.yaml``
    interpolates the run's ``bases.lb`` and ``bases.elastic``)."""

    lb: Any
    elastic: Any

    kind = KIND

    def __post_init__(self):
        for label, part, kinds in (("lb", self.lb, ("lb",)), ("elastic", self.elastic, ("elastic",))):
            if getattr(part, "kind", None) not in kinds:
                raise BasisError(f"hybrid basis: part {label!r} must be a {kinds[0]} basis builder, "
                                 f"got {getattr(part, 'kind', type(part).__name__)!r}")

    @property
    def k(self) -> int:
        return self.lb.k + self.elastic.k

    @property
    def blocks(self) -> tuple[int, int]:
        """Functions of the LB and of the elastic block."""
        return self.lb.k, self.elastic.k

    @property
    def parts(self) -> tuple:
        """The builders whose (cached) bases :meth:`combine` joins."""
        return self.lb, self.elastic

    def params(self) -> dict:
        return {"kind": KIND, "lb": self.lb.params(), "elastic": self.elastic.params()}

    def max_k(self, n_vertices: int) -> int:
        """``k`` when both parts fit a mesh of ``n_vertices``, else the most the binding part allows plus the
        other part's k (so ``k > max_k`` exactly when a part does not fit)."""
        return sum(min(p.k, p.max_k(n_vertices)) for p in self.parts)

    def combine(self, lb: Basis, elastic: Basis) -> Basis:
        return combine_bases(lb, elastic)

    def compute(self, mesh) -> Basis:
        return combine_bases(self.lb.compute(mesh), self.elastic.compute(mesh))
