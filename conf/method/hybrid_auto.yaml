# @package methods
# The automatic per-pair choice (AutoHybrid): LB only, elastic only and hybrid ZoomOut from the same LB
# start (null: the start's size); the map with the lowest (1 - target coverage) + round-trip residual is
# kept (no ground truth). results.csv gets auto_choice and every candidate's residuals. The sizes are the
# method's own (methods.hybrid_auto.1.refine.candidates.hybrid.end=[150,150], ...).
hybrid_auto:
  - {basis: lb, init: "${init}"}
  - basis: hybrid
    refine:
      _target_: elastic_bench.methods.refine.auto.AutoHybrid
      rule: combined
      candidates:
        lb: {_target_: elastic_bench.methods.refine.hybrid.HybridZoomOut, start: [null, 0], end: [100, 0], step: 1, regularized: true}
        elastic: {_target_: elastic_bench.methods.refine.hybrid.HybridZoomOut, start: [0, null], end: [0, 100], step: 1, regularized: true}
        hybrid: {_target_: elastic_bench.methods.refine.hybrid.HybridZoomOut, start: [null, 0], end: [100, 100], step: 1, regularized: true}
