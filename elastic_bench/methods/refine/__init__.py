"""Refiners: later stages of a method, one module per refiner (contract:
:class:`elastic_bench.contracts.Refiner`). A YAML in ``conf/refiner/`` (or a method's stage) names its class
by ``_target_``; the names below are re-exported for imports only."""

from elastic_bench.methods.refine.auto import AutoHybrid
from elastic_bench.methods.refine.bijective import BijectiveZoomOut
from elastic_bench.methods.refine.common import START_K, start_k
from elastic_bench.methods.refine.direct import DirectConversion
from elastic_bench.methods.refine.discrete_opt import DiscreteOptimization
from elastic_bench.methods.refine.hybrid import HybridZoomOut
from elastic_bench.methods.refine.pyfm import PyFMZoomOut
from elastic_bench.methods.refine.sampled import SampledZoomOut
from elastic_bench.methods.refine.zoomout import ZoomOut

__all__ = ["START_K", "AutoHybrid", "BijectiveZoomOut", "DirectConversion", "DiscreteOptimization", "HybridZoomOut", "PyFMZoomOut", "SampledZoomOut", "ZoomOut",
           "start_k"]
