# @package _global_
# LAB (Panine, Kirgo and Ovsjanikov, CGF 2022): landmark-preserving matching in the landmark-adapted basis,
# one initializer stage that reads only the pair's landmarks (elastic_bench/methods/lab/method.py). Self-contained:
# its basis bases.lab and every parameter are here. Values are the authors' (their release's
# shape_matching.m / compute_steklov_settings.m; the code is ours) unless marked ours.
bases:
  lab:
    _target_: elastic_bench.methods.lab.basis.LandmarkAdaptedBasis
    radius: 0.04       # ours: smallest geodesic disk radius, units of sqrt(area) (the authors refine the mesh instead)
    k_steklov: 10      # DS_num_eigs: Dirichlet-Steklov functions per landmark
    k_interior: 120    # num_LB_eigs: Dirichlet LB functions (ZoomOut's end)
    min_ring: 12       # ours: a landmark's radius grows (x1.25, the same on both shapes) until its rings have this many vertices
    mass: voronoi
    shift: -0.01       # shift-invert of the interior eigensolve (as the LB basis)
methods:
  lab:
    - basis: lab
      init:
        _target_: elastic_bench.methods.lab.method.LandmarkAdaptedMatching
        k_start: 20    # ZO_start: interior functions at the first ZoomOut step
        k_step: 5      # ZO_step
        n_shifts: 200  # num_shifts: ring rotations tried by the boundary initialization
