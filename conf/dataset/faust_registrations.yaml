# 20 original FAUST registrations (6890 vertices, identical connectivity): identity ground truth.
defaults:   # no landmarks: WKS descriptors start every method (override with init=...)
  - override /init@_global_.init: descriptors_no_landmarks
_target_: elastic_bench.datasets.faust_registrations.FaustRegistrationsDataset
root: ${data_root}/faust_registrations
pairs: all
name: faust_registrations
