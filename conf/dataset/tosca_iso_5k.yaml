# TOSCA isometric, remeshed to ~5k vertices (BCICP), 284 within-class test pairs (the list file has 284 lines).
defaults:   # no landmarks: WKS descriptors start every method (override with init=...)
  - override /init@_global_.init: descriptors_no_landmarks
_target_: elastic_bench.datasets.bcicp.BCICPDataset
root: ${data_root}/tosca_iso_5k
pairs_file: test_pairs.txt
within_class: true
classes: null
symmetric: true
maps: null               # a published map folder under vtx_5k/maps/ (e.g. WKSini_symm): the pairs' initial maps
maps_index_base: null    # null: 0 for BIM folders, 1 for the others
name: tosca_iso_5k
