# The projected elastic basis with the bending weight of the paper's Sec. 5.1 (delta^2 = 1e-5), its setting
# for strongly non-isometric pairs: the default of the synthetic pairs (with 1e-4 one of the two default
# pairs flips and elastic ZoomOut ends far behind LB, which the paper's non-isometric results contradict).
defaults:
  - elastic
  - _self_

bending_weight: 1.0e-5
