# @package eval.geodesics
# Shortest paths along mesh edges, as in the authors' code (overestimates geodesic distances).
_target_: elastic_bench.evaluation.geodesics.DijkstraGeodesics
