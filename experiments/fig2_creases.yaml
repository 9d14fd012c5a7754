# @package _global_
# Paper Fig. 2 analogue: two spheres with flat cut-outs of different size (the crease along the rim
# moves). Same 5 landmarks, ZoomOut k 5 -> 60 in the elastic and in the LB basis: the elastic basis is
# expected to align the creases, LB to smear them. lb_then_elastic: LB ZoomOut to 20, then elastic.
# The figure's measure is mean_set_distance@creases: the distance of the mapped source rim to the
# target's rim. mean_error is against the sphere parametrization, which does not align the rims (the cut
# heights differ; it maps the source rim about 0.10 away from the target's), so it is not this claim's score.
defaults:
  - override /dataset: synthetic
  - override /method: [elastic_vs_lb, lb_then_elastic]
  - override /basis@bases.elastic: elastic   # delta^2 = 1e-4, not the synthetic default's 1e-5

name: fig2_creases
dataset: {kind: cut_spheres, n_pairs: 3, source_vertices: 1500, target_vertices: 1800, cut_heights: [0.6, 0.1]}
init: {k: 5}
refiner: {k_max: 60}
figure:
  claim: "the elastic basis aligns creases that LB-based ZoomOut misaligns (score: mean_set_distance@creases)"
  quick: ["dataset.n_pairs=1", "refiner.k_max=30"]
  render: {pairs: [pair00], up: z, views: [[0, 0], [0, 180]]}
