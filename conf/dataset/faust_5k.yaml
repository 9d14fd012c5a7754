# FAUST remeshed to ~5k vertices (BCICP), 300 test pairs, .vts ground truth via the template (1-based).
defaults:   # no landmarks: WKS descriptors start every method (override with init=...)
  - override /init@_global_.init: descriptors_no_landmarks
_target_: elastic_bench.datasets.bcicp.BCICPDataset
root: ${data_root}/faust_5k
pairs_file: test_pairs.txt
symmetric: true
maps: null               # a published map folder under vtx_5k/maps/ (e.g. WKSini_symm): the pairs' initial maps
maps_index_base: null    # null: 0 for BIM folders, 1 for the others
name: faust_5k
