# @package _global_
# Paper Fig. 7 with SmoothShells, on a fixed subset: FAUST 5k, every 15th of the 300 test pairs from the
# first (the pairs of `shard=0 shard_count=15`, listed below so that one run holds them), 20 pairs.
# Elastic and LB ZoomOut exactly as experiments/fig7_faust.yaml, recomputed (they match the committed
# results/fig7_faust_wks rows within 1e-3 on 9 and 16 of the 20 pairs), plus SmoothShells (authors' defaults,
# k_max = 500, automatic: no initial map). Scored with the judge of the committed Fig. 7, heat(t_coef=0.5) on the
# mesh's own triangles (geodesics=heat_mesh), so that the three rows compare with results/fig7_faust_wks.
# Run: elastic-bench-figure smooth_shells_fig7_subset
defaults:
  - override /dataset: faust_5k
  - override /init: descriptors
  - override /refiner: zoomout
  - override /method: smooth_shells
  - override /geodesics: heat_mesh

name: smooth_shells_fig7_subset
pairs: [tr_reg_002__tr_reg_007, tr_reg_013__tr_reg_019, tr_reg_036__tr_reg_039, tr_reg_045__tr_reg_046,
        tr_reg_062__tr_reg_066, tr_reg_072__tr_reg_073, tr_reg_092__tr_reg_093, tr_reg_010__tr_reg_060,
        tr_reg_042__tr_reg_052, tr_reg_023__tr_reg_093, tr_reg_045__tr_reg_075, tr_reg_076__tr_reg_096,
        tr_reg_018__tr_reg_048, tr_reg_019__tr_reg_069, tr_reg_009__tr_reg_084, tr_reg_023__tr_reg_048,
        tr_reg_056__tr_reg_061, tr_reg_020__tr_reg_084, tr_reg_043__tr_reg_094, tr_reg_062__tr_reg_075]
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
  claim: >-
    elastic is comparable to SmoothShells on FAUST (similar results, a very low median error on about 95%
    of the pairs), both more accurate than LB ZoomOut
  notes:
    - "**Subset**: 20 of the 300 Fig. 7 test pairs, every 15th from the first in the dataset's pair order (= `shard=0 shard_count=15`); the full 300 pairs run through the Slurm launcher (`elastic-bench-figure fig7_faust --shards 15 method=smooth_shells geodesics=heat_mesh hydra/launcher=slurm ...`)."
    - "**Judge**: heat(t_coef=0.5) on the mesh's triangles, the judge of the committed results/fig7_faust_wks, so the elastic and ZoomOut rows here compare with that table's rows of the same pairs (they differ on some: see Checks)."
  quick: ["pairs=[tr_reg_002__tr_reg_007]", "refiner.k_max=50", "methods.smooth_shells.0.init.k_max=60",
          "bases.smooth_shells.k=69", "methods.smooth_shells.0.init.mcmc_proposals=5"]
  render: {pairs: [tr_reg_002__tr_reg_007], up: y, views: [[0, 0]]}
