# SHREC'07 watertight (Kim et al. benchmark layout: Meshes/<id>.off, Corrs/<id>.vts); not in shared data.
defaults:   # no landmarks: WKS descriptors start every method (override with init=...)
  - override /init@_global_.init: descriptors_no_landmarks
_target_: elastic_bench.datasets.shrec07.SHREC07Dataset
root: ${data_root}/shrec07
classes: null
pairs: all
name: shrec07
