# Embedded default: generated non-isometric pairs with creases, re-triangulated targets, exact ground truth
# (see elastic_bench/datasets/synthetic.py). kind: features | cut_spheres (the paper's Fig. 2 shapes).
defaults:   # strongly non-isometric pairs: the bending weight of Sec. 5.1 (bases.elastic.bending_weight=... overrides)
  - override /basis@_global_.bases.elastic: elastic_nonisometric
_target_: elastic_bench.datasets.synthetic.SyntheticDataset
n_pairs: 2
seed: 0
kind: features
source_vertices: 900
target_vertices: 1200
shared_fraction: 0.5     # fraction of source vertices that also appear in the target (the exact ground truth)
n_landmarks: 5
cut_heights: [0.6, 0.1]
name: null
