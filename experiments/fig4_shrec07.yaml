# @package _global_
# Paper Fig. 4 on its own data: SHREC'07 planes (class 4) and birds (class 13). A 5 x 5 functional map
# from five features (stand-in for the paper's hand-made map "created through the visual alignment of
# basis functions"), in the LB basis for ZoomOut and in the elastic basis for ours, each at k = 5,
# upsampled to k_max = 100. Scored on the benchmark's sparse features (11 per plane, 12 per bird),
# on the held-out features (mean_error@held_out) and up to left-right symmetry (Corrs/<class>.sym.info).
# Run: elastic-bench-figure fig4_shrec07   (all 380 pairs: elastic-bench-figure fig4_shrec07 pairs=null)
defaults:
  - override /dataset: shrec07
  - override /init: landmarks
  - override /refiner: zoomout
  - override /method: none

name: fig4_shrec07
dataset:
  classes: [4, 13]
  name: shrec07_subset_5_pairs_per_class
  # Five features a person aligning the shapes would look at: the extremities, and one feature off the
  # left-right symmetry plane on each side, plus one that tells top from bottom (the rudder; the bird's
  # upper side). Feature names: Corrs/c4.info, Corrs/c13.info.
  landmarks:
    4: [0, 1, 2, 7, 8]     # plane: tip of head, left and right major wing tips, tip of rudder, tip of tail
    13: [0, 2, 8, 5, 10]   # bird: tip of head, left and right wing tips, end of the bird, centre of the upper side
# A fixed subset, 5 of the 190 pairs of each class: numpy.random.default_rng(2023).choice(190, 5,
# replace=False), sorted, on the loader's pair order (planes first, then birds, same generator).
# (quoted: YAML would read 61__78 as the integer 6178)
pairs: ["61__78", "62__73", "63__68", "64__67", "66__70", "241__253", "243__255", "247__251", "249__255", "250__260"]
# align: deltas maps each of the five features onto its partner at k = 5 in both bases (for LB it is
# Eq. 15 itself; in the non-orthogonal elastic basis, Eq. 15's raw-value alignment misses them).
init: {k: 5, align: deltas}
refiner: {k_min: 5, k_max: 100}
methods:
  elastic:
    - {basis: elastic, init: "${init}"}
    - {basis: elastic, refine: "${refiner}"}
  zoomout:
    - {basis: lb, init: "${init}"}
    - {basis: lb, refine: "${refiner}"}
figure:
  claim: >-
    from the same 5 x 5 initialization (LB for ZoomOut, elastic for ours), ZoomOut upsampling to
    k = 100 shows visible artifacts (wings, tail) while the elastic basis nicely aligns the two shapes
  notes:
    - "**Subset**: 5 seeded pairs per class (planes 61__78, 62__73, 63__68, 64__67, 66__70; birds 241__253, 243__255, 247__251, 249__255, 250__260), not all 190 + 190; `pairs=null` runs all 380."
    - "**Initialization** (stand-in for the paper's hand-made 5 x 5 map): five features per pair as landmarks (plane: head, both major wing tips, rudder, tail; bird: head, both wing tips, end of the bird, upper side), one 5 x 5 map per basis (LB for ZoomOut, elastic for ours) that maps each of them onto its partner (`init.align=deltas`: the landmarks' delta functions are aligned, which is what the vertex-map conversion Eq. 13 compares). It is fair: both methods get the same five points and a start that is exact at them in their own basis; the rest of the features are never seen (`mean_error@held_out`)."
    - "**Scores**: mean_error on all features of the class (11 per plane, 12 per bird), mean_error@held_out on the 6 (plane) or 7 (bird) features that were not landmarks, mean_error_symmetric_aware: per map, the better of the ground truth and its left-right mirror (Corrs/4.sym.info, 13.sym.info)."
  groups: true   # one table per class
  quick: ["pairs=[61__78,241__253]", "refiner.k_max=30"]
  # 61__78: a pair like the paper's (two planes: wings, tail, rudder), chosen before any result; plus the
  # median pair of each class. The target's own normals are the reference (11-12 features give no dense map).
  render: {pairs: ["61__78"], median_pair: true, reference: false, up: z, views: [[90, 0], [0, 0]]}
