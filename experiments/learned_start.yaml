# @package _global_
# Issue 35: Fig. 7's refinements from a LEARNED start. DiffusionNet features (init=learned_features, the shared
# FAUST HKS weights, k = 30 as in training) refined by LB ZoomOut, elastic ZoomOut and hybrid ZoomOut, beside the
# WKS + orientation start of Fig. 7 (init=descriptors_oriented, k = 20) refined by LB and elastic ZoomOut.
# Every refinement runs as in Fig. 7: k 20 -> 150, step 1 (from the start's vertex map at k = 20); hybrid from
# (20, 0) to (75, 75), i.e. 150 functions in all, step 1.
# The weights saw FAUST shapes 0-79 in training: only CLEAN pairs (both shapes in 80-99) are here. The pairs are a
# FIXED SUBSET chosen before any result, sized by the measured cost to about an hour of this shared machine: the
# 190 unordered pairs among shapes 80-99 in lexicographic order, every 10th one from the first (19 pairs), listed
# below as dataset.pairs; results/learned_start/ labels it a subset everywhere. (Every 5th, 38 pairs, was planned
# from 70 s of one core per pair; under the machine's load a pair took 220 s of wall time, so the list was halved
# to every 10th, a subset of the first, before any result was read.)
defaults:
  - override /dataset: faust_5k
  - override /init: learned_features
  - override /refiner: zoomout
  - override /method: none

name: learned_start
init: {k: 30}   # the learned start at the size the weights were trained with
refiner: {k_min: 20, k_max: 150}
methods:
  learned_zoomout:
    - {basis: lb, init: "${init}"}
    - {basis: lb, refine: "${refiner}"}
  learned_elastic:
    - {basis: lb, init: "${init}"}
    - {basis: elastic, refine: "${refiner}"}
  learned_hybrid:
    - {basis: lb, init: "${init}"}
    - {basis: hybrid, refine: {_target_: elastic_bench.methods.refine.hybrid.HybridZoomOut, start: [20, 0], end: [75, 75], step: 1}}
  wks_zoomout:   # init=descriptors_oriented at Fig. 7's k = 20 (conf/init/descriptors_oriented.yaml)
    - basis: lb
      init: &wks
        _target_: elastic_bench.methods.init.descriptors.DescriptorInit
        k: 20
        n_descriptors: 100
        k_descriptors: 128
        landmarks: false
        subsample_step: 5
        w_descr: 1.0
        w_lap: 1.0e-2
        w_dcomm: 1.0e-1
        w_orient: 0.1
        orient_reversing: false
    - {basis: lb, refine: "${refiner}"}
  wks_elastic:
    - {basis: lb, init: *wks}
    - {basis: elastic, refine: "${refiner}"}
dataset:
  pairs: [
    "tr_reg_080 tr_reg_081", "tr_reg_080 tr_reg_091", "tr_reg_081 tr_reg_083", "tr_reg_081 tr_reg_093",
    "tr_reg_082 tr_reg_086", "tr_reg_082 tr_reg_096", "tr_reg_083 tr_reg_090", "tr_reg_084 tr_reg_085",
    "tr_reg_084 tr_reg_095", "tr_reg_085 tr_reg_091", "tr_reg_086 tr_reg_088", "tr_reg_086 tr_reg_098",
    "tr_reg_087 tr_reg_096", "tr_reg_088 tr_reg_095", "tr_reg_089 tr_reg_095", "tr_reg_090 tr_reg_096",
    "tr_reg_091 tr_reg_098", "tr_reg_093 tr_reg_095", "tr_reg_095 tr_reg_096"
  ]
figure:
  claim: >-
    issue 35: from DiffusionNet features, the elastic or hybrid refinement gives a pair median below 0.05 on
    97% or more of the clean FAUST test pairs (the paper: 95% from its WKS start)
  quick: ["pairs=1", "refiner.k_max=30", "methods.learned_hybrid.1.refine.end=[15,15]"]
  notes:
    - "A FIXED SUBSET: 19 of the 190 clean FAUST 5k pairs (both shapes in 80-99, every 10th in lexicographic order from the first), chosen before any result."
    - "Weights: ../shared/models/diffusionnet/faust_hks.pth (trained on FAUST 5k shapes 0-79); no pair here touches a training shape."
