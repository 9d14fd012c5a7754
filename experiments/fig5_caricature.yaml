# @package _global_
# Paper Fig. 5: caricature pairs (homer, head), 5 landmarks, ZoomOut k 5 -> 100, elastic basis with
# delta = 10^-2.5 (bending weight 1e-5) versus LB ZoomOut (ours, and pyFM's as the external reference)
# and SmoothShells (Eisenberger et al. 2020, automatic: no landmarks), LAB (Panine et al. 2022, from the
# same 5 landmarks) and RHM (Ezuz et al. 2019) from the LB ZoomOut map of the same 5 landmarks
# (conf/method/rhm.yaml).
# Run: elastic-bench-figure fig5_caricature   (or elastic-bench experiments=fig5_caricature)
defaults:
  - override /dataset: caricature
  - override /init: landmarks
  - override /refiner: zoomout
  - override /method: [elastic_vs_lb, smooth_shells, lab, rhm]   # + SmoothShells (authors' defaults, k_max = 500), LAB, RHM

name: fig5_caricature
init: {k: 5}
refiner: {k_max: 100}
bases:
  elastic: {bending_weight: 1.0e-5}
methods:
  pyfm_zoomout:
    - {basis: lb, init: "${init}"}
    - basis: lb
      refine: {_target_: elastic_bench.methods.refine.pyfm.PyFMZoomOut, k_min: "${init.k}", k_max: "${refiner.k_max}", step: 1}
figure:
  claim: "elastic outperforms ZoomOut (LB) and SmoothShells on both caricature pairs"
  quick: ["pairs=[homerA__homerB]", "refiner.k_max=30", "methods.smooth_shells.0.init.k_max=40",
          "bases.smooth_shells.k=49", "methods.smooth_shells.0.init.mcmc_proposals=5",
          "bases.lab.k_interior=40", "methods.lab.0.init.k_step=10",
          "methods.rhm.1.refine.k_max=30", "methods.rhm.2.refine.iterations_max=30", "methods.rhm.2.refine.growth=10",
          "methods.rhm.2.refine.projection=vertex"]
  render: {pairs: [homerA__homerB, headA__headB], up: y, views: [[0, 0], [0, 180]]}
