# WKS descriptors (no landmarks) plus Ren et al. 2018's orientation-preserving term (pyFM's w_orient).
# w_orient = 0.1 was chosen on 8 FAUST pairs outside test_pairs.txt from the grid 0, 0.01, 0.1, 1
# (python -m elastic_bench.publish.orientation_check; results/orientation_check/README.md), and on those pairs
# this initializer beats the release objective (init=wks_orientation): the initializer of Fig. 7. Its
# sign is checked by tests/test_orientation.py; orient_reversing: true lands on the left-right mirror.
defaults:
  - descriptors
  - _self_

landmarks: false
w_orient: 0.1
orient_reversing: false
