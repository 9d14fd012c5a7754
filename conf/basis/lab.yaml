# The landmark-adapted basis (LAB, Panine, Kirgo and Ovsjanikov 2022): Dirichlet-Steklov functions on the
# rings around geodesic disks cut at the landmarks, then Dirichlet LB functions (elastic_bench/methods/lab/basis.py).
# Its functions depend on the pair's landmarks: method=lab builds them per pair; per mesh (what the runner
# caches, no landmarks) it is its landmark-free limit, k_interior LB eigenfunctions, carrying these parameters.
_target_: elastic_bench.methods.lab.basis.LandmarkAdaptedBasis
radius: 0.04        # ours: disk radius, units of sqrt(area) (the authors refine the mesh to cut 0.5 x the shortest edge)
k_steklov: 10       # authors: DS_num_eigs = 10 Dirichlet-Steklov functions per landmark
k_interior: 120     # authors: num_LB_eigs = 120 Dirichlet LB functions
min_ring: 12        # ours: a landmark's radius grows (x1.25, the same on both shapes) until its rings have this many vertices
mass: voronoi
shift: -0.01        # shift-invert of the interior eigensolve (as the LB basis)
