# pyFM's zoomout_refine as the external reference (orthonormal LB basis only).
_target_: elastic_bench.methods.refine.pyfm.PyFMZoomOut
k_min: null              # null: the start map's size (the initializer's k), 20 for a map without one
k_max: 100
step: 1
orthonormal_tol: 1.0e-6  # how far the bases may be from orthonormal
