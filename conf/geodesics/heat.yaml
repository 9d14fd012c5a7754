# @package eval.geodesics
# The default judge: the heat method on the intrinsic Delaunay triangulation (elastic_bench/evaluation/geodesics.py).
_target_: elastic_bench.evaluation.geodesics.HeatGeodesics
t_coef: 1.0                         # t = t_coef * (mean edge length)^2
triangulation: intrinsic_delaunay   # `mesh`: the cotan heat method on the mesh's own triangles (wrong on slivers)
block_bytes: 67108864              # memory of one block of distance rows
