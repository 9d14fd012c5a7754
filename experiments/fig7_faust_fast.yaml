# @package _global_
# Fig. 7 with ZoomOut's fast, approximate variant (issue 14, item 6): experiments/fig7_faust (same pairs, start,
# bases and judge) with both refinements on 1000 farthest-point samples per shape, k growing by 5, one
# full-resolution search at the end (refiner=zoomout_sampled, elastic_bench/methods/refine/sampled.py). Not the paper's
# setting: compare it with results/fig7_faust. Run: elastic-bench-figure fig7_faust_fast --shards 2 hydra/launcher=joblib_local
defaults:
  - fig7_faust
  - override /refiner: zoomout_sampled

name: fig7_faust_fast
refiner: {step: 5}
