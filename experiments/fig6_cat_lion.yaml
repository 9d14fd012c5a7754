# @package _global_
# Paper Fig. 6: lion -> cat. An LB functional map of size 20 from WKS descriptors, 5 landmarks and
# Laplacian commutativity, converted to a vertex map, then upsampled from k = 35 to 200 with the elastic
# basis and with LB ZoomOut; also from the authors' initial map. Evaluated on lion2cat (dense,
# approximate) and on the 55 Sumner markers (column mean_error@markers). SmoothShells (Eisenberger et al.
# 2020) runs automatically, without the initial maps.
defaults:
  - override /dataset: cat_lion
  - override /init: descriptors
  - override /refiner: zoomout
  - override /method: smooth_shells   # SmoothShells (authors' defaults); the other methods are below

name: fig6_cat_lion
init: {k: 20}
refiner: {k_min: 35, k_max: 200}
bases:
  lb: {k: 200}
  elastic: {k: 200}
methods:
  descriptors+elastic:
    - {basis: lb, init: "${init}"}
    - {basis: elastic, refine: "${refiner}"}
  descriptors+zoomout:
    - {basis: lb, init: "${init}"}
    - {basis: lb, refine: "${refiner}"}
  authors_init+elastic:
    - {basis: lb, init: {_target_: elastic_bench.methods.init.file_map.FileMapInit}}
    - {basis: elastic, refine: "${refiner}"}
  authors_init+zoomout:
    - {basis: lb, init: {_target_: elastic_bench.methods.init.file_map.FileMapInit}}
    - {basis: lb, refine: "${refiner}"}
figure:
  claim: "from the same initial maps, the elastic basis gives a more accurate lion -> cat map than ZoomOut; elastic is also better than SmoothShells"
  quick: ["refiner.k_max=60", "bases.lb.k=60", "bases.elastic.k=60", "methods.smooth_shells.0.init.k_max=40",
          "bases.smooth_shells.k=49", "methods.smooth_shells.0.init.mcmc_proposals=5"]
  render: {pairs: [lion-00__cat-00], up: y, views: [[0, 0], [0, 90]]}
