"""Initializers: the first stage of a method, one module per kind of start (contract:
:class:`elastic_bench.contracts.Initializer`). A YAML in ``conf/init/`` names its class by ``_target_``;
the names below are re-exported for imports only."""

from elastic_bench.methods.init.common import InitializerError, pair_landmarks
from elastic_bench.methods.init.descriptors import DescriptorInit, OrientedDescriptorInit
from elastic_bench.methods.init.file_map import FileMapInit
from elastic_bench.methods.init.from_ground_truth import GroundTruthProjection, NoisyGroundTruth
from elastic_bench.methods.init.identity import IdentityInit
from elastic_bench.methods.init.landmarks import LandmarkInit

__all__ = ["DescriptorInit", "FileMapInit", "GroundTruthProjection", "IdentityInit", "InitializerError", "LandmarkInit",
           "NoisyGroundTruth", "OrientedDescriptorInit", "pair_landmarks"]
