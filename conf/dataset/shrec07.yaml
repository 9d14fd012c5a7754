# SHREC'07 watertight (Kim et al. benchmark layout: Meshes/<id>.off, Corrs/<id>.vts); the shared data
# holds the Plane (4) and Bird (13) classes. A full copy of the benchmark: dataset.root=<its folder>.
defaults:   # no landmarks: WKS descriptors start every method (override with init=...)
  - override /init@_global_.init: descriptors_no_landmarks
_target_: elastic_bench.datasets.shrec07.SHREC07Dataset
root: ${data_root}/shrec07_plane_bird
classes: null
pairs: all
name: shrec07
landmarks: null          # {class: [feature numbers]}: those features become the pairs' landmarks
