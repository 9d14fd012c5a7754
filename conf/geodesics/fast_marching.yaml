# @package eval.geodesics
# Fast marching (potpourri3d); fails on non-manifold vertices (SCAPE's pinched vertex).
_target_: elastic_bench.evaluation.geodesics.FastMarchingGeodesics
