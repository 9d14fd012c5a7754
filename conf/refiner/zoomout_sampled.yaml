# Fast, approximate ZoomOut (the ZoomOut paper's acceleration): iterations on farthest-point samples, then one
# full-resolution search (elastic_bench/methods/refine/sampled.py). Not the faithful default (refiner=zoomout).
_target_: elastic_bench.methods.refine.sampled.SampledZoomOut
k_min: null              # null: the start map's size (the initializer's k), 20 for a map without one
k_max: 100
step: 1
samples: 1000            # farthest-point samples per shape (ours; at or above the vertex count: every vertex)
regularized: true        # Eq. 13; false: the adjoint-based Eq. 16
fast: true               # required: the samples live on the orthonormalized bases
backend: auto            # nearest-neighbour backend (elastic_bench/core/knn.py)
max_condition: 1.0e10    # largest condition number of a reduced mass
