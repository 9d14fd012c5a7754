# @package _global_
# Fig. 7 with ZoomOut growing k by 5 (issue 14, item 6): experiments/fig7_faust (same pairs, start, bases and
# judge) with refiner.step=5, every search on all vertices. Approximate, not the paper's setting: compare it
# with results/fig7_faust. Run: elastic-bench-figure fig7_faust_step5 --shards 2 hydra/launcher=joblib_local
defaults:
  - fig7_faust

name: fig7_faust_step5
refiner: {step: 5}
