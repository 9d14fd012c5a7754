# @package methods
# LB ZoomOut to k = 20, then hybrid ZoomOut from (20 LB, 10 elastic) to (100, 100), the hybrid paper's
# schedule (its code: (20, 10) -> (100, 100), one function a step). The sizes are the method's own
# (methods.lb_then_hybrid.2.refine.end=[150,150]).
lb_then_hybrid:
  - {basis: lb, init: "${init}"}
  - basis: lb
    refine: {_target_: elastic_bench.methods.refine.zoomout.ZoomOut, k_max: 20, step: 1}
  - basis: hybrid
    refine:
      _target_: elastic_bench.methods.refine.hybrid.HybridZoomOut
      start: [20, 10]
      end: [100, 100]
      step: 1
      interleave: even
      weight: 1.0
      regularized: true
