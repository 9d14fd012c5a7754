# Functional map from learned DiffusionNet features (Sharp et al., ToG 2022; elastic_bench/learned/, needs the
# optional extra: pip install -e ".[learned]"), least squares with Laplacian commutativity, in the stage's basis
# (lb, or elastic directly). The shared weights (../shared/models/diffusionnet/: faust_hks, faust_xyz, scape_hks,
# scape_xyz) were trained on FAUST 5k shapes 0-79 (resp. SCAPE's training split): report FAUST pairs that touch
# a training shape apart from the clean test pairs (both shapes in 80-99). docs/methods/learned-features.md
_target_: elastic_bench.methods.init.learned_features.LearnedFeatureInit
weights: ${data_root}/../models/diffusionnet/faust_hks.pth   # a DiffusionNet state dict (.pth), checked before any work
descriptor: auto         # network input: hks (16 channels), xyz (3) or auto (from the weights' input width)
k: 20                    # size of the functional map (30 in training, as experiments/learned_start; 20 fits lb_then_elastic)
k_eig: 128               # LB eigenpairs the network diffuses in (128 in training)
w_lap: 1.0e-3            # Laplacian-commutativity weight (1e-3 in training)
regularized: true        # vertex map by Eq. 13 (else Eq. 16)
