# SCAPE (Kim et al. 2011 copy): identity ground truth, or the 36 feature points (ground_truth: features).
defaults:   # no landmarks: WKS descriptors start every method (override with init=...)
  - override /init@_global_.init: descriptors_no_landmarks
_target_: elastic_bench.datasets.scape.SCAPEDataset
root: ${data_root}/scape
pairs: reference
ground_truth: identity
name: scape
