# @package methods
# Hybrid ZoomOut (LB + elastic blocks, block-diagonal map) from the initializer's LB map: the LB block starts
# at the initializer's k (null: the start's size), the elastic block at 0, and both grow evenly to `end`
# (e.g. (5, 0) -> (100, 100)). The method owns its sizes: methods.hybrid.1.refine.end=[150,150]; the elastic
# block's weight in the joint vertex-map search: methods.hybrid.1.refine.weight=...
hybrid:
  - {basis: lb, init: "${init}"}
  - basis: hybrid
    refine:
      _target_: elastic_bench.methods.refine.hybrid.HybridZoomOut
      start: [null, 0]
      end: [100, 100]
      step: 1
      interleave: even
      weight: 1.0
      regularized: true
