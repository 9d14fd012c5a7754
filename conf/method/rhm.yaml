# @package _global_
# Reversible Harmonic Maps (Ezuz, Solomon and Ben-Chen, ACM TOG 2019): elastic_bench/methods/rhm/, written here
# from the paper in numpy/scipy. Self-contained: its own start (5 landmarks, Eq. 15, then LB ZoomOut
# 5 -> 100: our choice of start, the LB ZoomOut map of the same landmarks) and the RHM stage.
# RHM values: the authors' (alpha, beta, the growth of beta, iteration limits, d = 8); the rest says where it comes from.
methods:
  rhm:
    - basis: lb
      init: {_target_: elastic_bench.methods.init.landmarks.LandmarkInit, k: 5}
    - basis: lb
      refine: {_target_: elastic_bench.methods.refine.zoomout.ZoomOut, k_min: 5, k_max: 100, step: 1}
    - basis: lb   # unused by RHM (it reads the meshes); a stage names a basis
      refine:
        _target_: elastic_bench.methods.rhm.method.ReversibleHarmonicMaps
        dimension: 8             # embedding dimension (the paper's R^8)
        samples: 500             # ours: farthest-point samples for the MDS (geodesic distance matrix 500 x 500)
        smacof_iterations: 100   # ours: stress refinement of classical MDS
        alpha: 5.0e-4            # Dirichlet weight; reversibility weighs 1 - alpha
        beta: 5.0e-3             # coupling (penalty) weight of the free images ...
        growth: 100              # ... grown as beta * min(iteration, 100)
        iterations_max: 200
        iterations_min: 20
        tolerance: 1.0e-9        # stop: total energy moved less than this over 10 iterations
        projection: precise      # map step: vertex-to-point (precise); "vertex": nearest vertex, faster
        neighbors: 4             # ours: precise search on the faces around the 4 nearest embedded vertices (+ current face)
        pin_landmarks: true      # ours: the pair's landmarks stay on their partners
