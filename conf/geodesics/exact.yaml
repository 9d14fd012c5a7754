# @package eval.geodesics
# Exact polyhedral geodesics (MMP, pygeodesic): the reference; slow (~0.1-1 s per source row).
_target_: elastic_bench.evaluation.geodesics.ExactGeodesics
