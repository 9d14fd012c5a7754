# Discrete optimization of two vertex maps (Ren, Melzi, Wonka and Ovsjanikov, SGP 2021), in any basis
# (orthonormalized as ZoomOut is): each size, the map source -> target and the map target -> source are one
# nearest-neighbour search each, for ZoomOut's coupling term plus a bijectivity term (the composition of the two
# maps is the identity), then both functional maps are recomputed (elastic_bench/methods/refine/discrete_opt.py).
_target_: elastic_bench.methods.refine.discrete_opt.DiscreteOptimization
k_min: null              # null: the start map's size (the initializer's k), 20 for a map without one
k_max: 100
step: 1
coupling: 1.0            # weight of ZoomOut's term (the release's couple_weight)
bijectivity: 1.0         # weight of the composition term (bij_weight); 0 is ZoomOut
inner: 1                 # alternations of maps and functional maps per size
backend: auto            # nearest-neighbour backend (elastic_bench/core/knn.py)
max_condition: 1.0e10    # largest condition number of a reduced mass
