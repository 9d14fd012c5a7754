# Seeded perturbation of the ground-truth map (robustness studies).
_target_: elastic_bench.methods.init.from_ground_truth.NoisyGroundTruth
sigma: 0.02
seed: 0
