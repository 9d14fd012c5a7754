# FAUST remeshed to ~5k vertices (BCICP), 300 test pairs, .vts ground truth via the template (1-based).
defaults:   # no landmarks: WKS descriptors start every method (override with init=...)
  - override /init@_global_.init: descriptors_no_landmarks
_target_: elastic_bench.datasets.bcicp.BCICPDataset
root: ${data_root}/faust_5k
pairs_file: test_pairs.txt
symmetric: true
name: faust_5k
