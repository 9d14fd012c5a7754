# Convert the start map to a functional map at k and back, no upsampling.
_target_: elastic_bench.methods.refine.direct.DirectConversion
k: 100
regularized: true
fast: true               # orthonormalized path; false: explicit formulas
backend: auto            # nearest-neighbour backend (elastic_bench/core/knn.py)
max_condition: 1.0e10    # largest condition number of a reduced mass
