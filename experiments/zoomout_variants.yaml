# @package _global_
# Issue 14, item 4: ZoomOut's fast variants against the faithful one, for LB and elastic, from Fig. 7's start
# (LB functional map at k = 20 from WKS descriptors; one descriptor initialization per pair, shared by all
# methods). Faithful: step 1 on every vertex. step5: k grows by 5. sampled: iterations on 1000 farthest-point
# samples per shape, one full-resolution search at the end (elastic_bench/methods/refine/sampled.py). Approximate
# variants are options, never defaults. Run on every 15th FAUST test pair: shard=0 shard_count=15 (20 pairs).
defaults:
  - override /dataset: faust_5k
  - override /method: none

name: zoomout_variants
bases:
  lb: {k: 150}
  elastic: {k: 150}
methods:
  lb:
    - {basis: lb, init: &init {_target_: elastic_bench.methods.init.descriptors.DescriptorInit, k: 20, landmarks: false}}
    - {basis: lb, refine: {_target_: elastic_bench.methods.refine.zoomout.ZoomOut, k_min: 20, k_max: 150, step: 1}}
  lb_step5:
    - {basis: lb, init: *init}
    - {basis: lb, refine: {_target_: elastic_bench.methods.refine.zoomout.ZoomOut, k_min: 20, k_max: 150, step: 5}}
  lb_sampled:
    - {basis: lb, init: *init}
    - {basis: lb, refine: {_target_: elastic_bench.methods.refine.sampled.SampledZoomOut, k_min: 20, k_max: 150, step: 1, samples: 1000}}
  lb_sampled_step5:
    - {basis: lb, init: *init}
    - {basis: lb, refine: {_target_: elastic_bench.methods.refine.sampled.SampledZoomOut, k_min: 20, k_max: 150, step: 5, samples: 1000}}
  elastic:
    - {basis: lb, init: *init}
    - {basis: elastic, refine: {_target_: elastic_bench.methods.refine.zoomout.ZoomOut, k_min: 20, k_max: 150, step: 1}}
  elastic_step5:
    - {basis: lb, init: *init}
    - {basis: elastic, refine: {_target_: elastic_bench.methods.refine.zoomout.ZoomOut, k_min: 20, k_max: 150, step: 5}}
  elastic_sampled:
    - {basis: lb, init: *init}
    - {basis: elastic, refine: {_target_: elastic_bench.methods.refine.sampled.SampledZoomOut, k_min: 20, k_max: 150, step: 1, samples: 1000}}
  elastic_sampled_step5:
    - {basis: lb, init: *init}
    - {basis: elastic, refine: {_target_: elastic_bench.methods.refine.sampled.SampledZoomOut, k_min: 20, k_max: 150, step: 5, samples: 1000}}
