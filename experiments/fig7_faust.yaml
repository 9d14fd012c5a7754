# @package _global_
# Paper Fig. 7: FAUST 5k, 300 test pairs. Initial LB functional map at k = 20 from WKS descriptors with
# Ren et al. 2018's orientation-preserving term (init=descriptors_oriented, checked against the dataset's
# published maps in results/orientation_check; the dataset's own preserving maps are not available for
# FAUST), refined from 20 to 150 with the elastic basis and with LB ZoomOut. Vertex-wise cumulative
# curves and the per-pair-median curves. The start without the orientation term: fig7_faust_wks.
defaults:
  - override /dataset: faust_5k
  - override /init: descriptors_oriented
  - override /refiner: zoomout
  - override /method: none

name: fig7_faust
init: {k: 20}
refiner: {k_min: 20, k_max: 150}
methods:
  elastic:
    - {basis: lb, init: "${init}"}
    - {basis: elastic, refine: "${refiner}"}
  zoomout:
    - {basis: lb, init: "${init}"}
    - {basis: lb, refine: "${refiner}"}
figure:
  claim: "refinement with the elastic basis is more accurate than LB ZoomOut on FAUST (both plots)"
  quick: ["pairs=2", "refiner.k_max=50"]
  render: {pairs: [tr_reg_080__tr_reg_081], up: y, views: [[0, 0]]}
