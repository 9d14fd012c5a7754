# @package eval.geodesics
# The cotan heat method on the mesh's own triangles, as first stated: accurate on well-shaped meshes,
# badly wrong (negative, a third of the truth) on meshes with thin obtuse triangles. For comparison only.
_target_: elastic_bench.evaluation.geodesics.HeatGeodesics
t_coef: 0.5
triangulation: mesh
block_bytes: 67108864              # memory of one block of distance rows
