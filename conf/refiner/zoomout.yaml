# Generalized ZoomOut (Algorithm 1) for non-orthogonal bases.
_target_: elastic_bench.methods.refine.zoomout.ZoomOut
k_min: null              # null: the start map's size (the initializer's k), 20 for a map without one
k_max: 100
step: 1
regularized: true        # Eq. 13; false: the adjoint-based Eq. 16
fast: true               # orthonormalized path (one Cholesky per shape); false: explicit formulas
backend: auto            # nearest-neighbour backend (elastic_bench/core/knn.py)
max_condition: 1.0e10    # largest condition number of a reduced mass
