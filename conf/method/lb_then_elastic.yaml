# @package methods
# LB ZoomOut up to k = 20, then the run's refiner in the elastic basis from 20 on (its k_min: null starts
# at the previous stage's size): robust on strongly non-isometric pairs where a tiny landmark map in the
# elastic basis fails (DESIGN.md sec. 4).
lb_then_elastic:
  - {basis: lb, init: "${init}"}
  - basis: lb
    refine: {_target_: elastic_bench.methods.refine.zoomout.ZoomOut, k_max: 20, step: 1}
  - {basis: elastic, refine: "${refiner}"}
