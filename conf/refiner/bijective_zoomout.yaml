# Adjoint bijective ZoomOut (Viganò and Melzi 2023), in any basis (orthonormalized as ZoomOut is):
# the functional map is fitted through the map's image, || Phi2[p2p] D - Phi1 ||, which pushes the map
# towards covering the target (elastic_bench/methods/refine/bijective.py).
_target_: elastic_bench.methods.refine.bijective.BijectiveZoomOut
k_min: null              # null: the start map's size (the initializer's k), 20 for a map without one
k_max: 100
step: 1
weighted: true           # the least squares weighted by the lumped mass; false: plain, as the authors' release
backend: auto            # nearest-neighbour backend (elastic_bench/core/knn.py)
max_condition: 1.0e10    # largest condition number of a reduced mass
