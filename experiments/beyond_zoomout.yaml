# @package _global_
# Beyond ZoomOut on non-isometric pairs (issue 33): LB and elastic ZoomOut against the adjoint bijective
# ZoomOut (Viganò and Melzi 2023) and the discrete optimization with coupling and bijectivity terms (Ren et al.
# 2021) in both bases, all from the published WKSini_direct start of the TOSCA
# non-isometric pairs, beside the start itself; the published BCICP maps from the same start are scored by
# a second run (dataset.maps=WKSini_direct_BCICP method=published). The bending weight is the paper's
# non-isometric one (Sec. 5.1, delta^2 = 1e-5), k 20 -> 100 at step 1, all fixed before any result.
# Publication: results/beyond_zoomout/ (a fixed subset: every 8th pair of test_pairs.txt from the first,
# 10 of the 79, chosen by list position; the first plan, every 4th pair, did not fit the session's time).
defaults:
  - override /dataset: tosca_noniso_dev
  - override /init: file_map
  - override /basis@bases.elastic: elastic_nonisometric
  - override /method: none

name: beyond_zoomout
refiner: {k_min: 20, k_max: 100, step: 1}
methods:
  start:
    - {basis: lb, init: "${init}"}
  lb:
    - {basis: lb, init: "${init}"}
    - {basis: lb, refine: "${refiner}"}
  elastic:
    - {basis: lb, init: "${init}"}
    - {basis: elastic, refine: "${refiner}"}
  lb_bijective:
    - {basis: lb, init: "${init}"}
    - {basis: lb, refine: {_target_: elastic_bench.methods.refine.bijective.BijectiveZoomOut, k_min: "${refiner.k_min}", k_max: "${refiner.k_max}", step: "${refiner.step}"}}
  elastic_bijective:
    - {basis: lb, init: "${init}"}
    - {basis: elastic, refine: {_target_: elastic_bench.methods.refine.bijective.BijectiveZoomOut, k_min: "${refiner.k_min}", k_max: "${refiner.k_max}", step: "${refiner.step}"}}
  lb_discrete:
    - {basis: lb, init: "${init}"}
    - {basis: lb, refine: {_target_: elastic_bench.methods.refine.discrete_opt.DiscreteOptimization, k_min: "${refiner.k_min}", k_max: "${refiner.k_max}", step: "${refiner.step}"}}
  elastic_discrete:
    - {basis: lb, init: "${init}"}
    - {basis: elastic, refine: {_target_: elastic_bench.methods.refine.discrete_opt.DiscreteOptimization, k_min: "${refiner.k_min}", k_max: "${refiner.k_max}", step: "${refiner.step}"}}
figure:
  claim: "bijective refinements in the LB and the elastic basis against ZoomOut and the published BCICP maps, from the same published start"
  quick: ["pairs=1", "refiner.k_max=30"]
