# The ground-truth map represented at k and converted back (ablations, paper Fig. 9/10).
_target_: elastic_bench.methods.init.from_ground_truth.GroundTruthProjection
k: 10
regularized: true        # vertex map by Eq. 13 (false: Eq. 16)
