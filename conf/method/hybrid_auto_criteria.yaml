# @package methods
# The automatic per-pair choice (AutoHybrid) by the criteria of each candidate's final vertex map (no ground
# truth): the candidates of hybrid_auto (LB only, elastic only, hybrid ZoomOut from the same LB start), each
# scored by the smoothed-curvature residual, the landmark residual and the conformal distortion, ranked within
# the pair, weighted 3 : 1 : 1; the lowest sum is kept. The weights are the rule fitted on all nine datasets of
# results/beyond_zoomout/auto_choice/three_candidates (its held-out verdicts per dataset there); results.csv gets
# every candidate's criteria. hybrid_auto keeps its own rule.
hybrid_auto_criteria:
  - {basis: lb, init: "${init}"}
  - basis: hybrid
    refine:
      _target_: elastic_bench.methods.refine.auto.AutoHybrid
      rule: criteria
      weights: {curvature: 3.0, landmarks: 1.0, conformal: 1.0}
      normalization: rank
      candidates:
        lb: {_target_: elastic_bench.methods.refine.hybrid.HybridZoomOut, start: [null, 0], end: [100, 0], step: 1, regularized: true}
        elastic: {_target_: elastic_bench.methods.refine.hybrid.HybridZoomOut, start: [0, null], end: [0, 100], step: 1, regularized: true}
        hybrid: {_target_: elastic_bench.methods.refine.hybrid.HybridZoomOut, start: [null, 0], end: [100, 100], step: 1, regularized: true}
