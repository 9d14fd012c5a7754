# @package _global_
# Paper Fig. 7 as first published here (results/fig7_faust_wks): FAUST 5k, 300 test pairs, initial LB
# functional map at k = 20 from WKS descriptors *without* the orientation term, refined from 20 to 150
# with the elastic basis and with LB ZoomOut; scored with the judge of that run, heat(t_coef=0.5) on the
# mesh's own triangles. Kept so that experiments/fig7_faust.yaml (orientation-aware start) has its
# before. Run: elastic-bench-figure fig7_faust_wks
defaults:
  - override /dataset: faust_5k
  - override /init: descriptors
  - override /refiner: zoomout
  - override /method: none
  - override /geodesics: heat_mesh

name: fig7_faust_wks
init: {k: 20, landmarks: false}   # BCICP sets have no landmarks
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
