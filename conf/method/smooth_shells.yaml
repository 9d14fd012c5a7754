# @package _global_
# SmoothShells (Eisenberger, Laehner and Cremers, CVPR 2020): elastic_bench/methods/smooth_shells/.
# One initializer-free stage in its own LB basis (constant kept, k_max + sigmoid_width - 1 functions).
# Defaults are the authors' (their release's standardparams.m / layeredmatching.m / initMCMC.m /
# smoothshapesigmoid.m; values are facts, the code is ours): the comment names each one's origin.
bases:
  smooth_shells:
    _target_: elastic_bench.bases.laplace.LaplaceBeltramiBasis
    k: 509    # k_max + sigmoid_width - 1: lower it with k_max (a too small k is an error before any work)
    drop_constant: false
    mass: voronoi
methods:
  smooth_shells:
    - basis: smooth_shells
      init:
        _target_: elastic_bench.methods.smooth_shells.method.SmoothShells
        k_max: 500                   # kMax: largest shell (Sec. 6: "k = 500")
        n_levels: 50                 # kArrayLength: levels 20 + round(linspace(1, (k_max-20)^(1/4), 50)^4)
        sigmoid_width: 10            # smoothThresh: functions from s_k = 1/2 (i = k) down to truncation (Eq. 2)
        sigmoid_truncation: 0.01     # truncthresh: the sigmoid weight where the shell is cut
        spectral_weight: 0.25        # facFeat: weight of the spectral coordinates Phi C in the product space
        normal_damping: 0.04         # normalDamping: weight of the shell normals in the product space
        normal_damping_from: 10      # normals enter for k > 10
        arap_weight: 0.02            # lambdaArapInit: ARAP weight * sqrt(k - arap_from); 0 switches ARAP off
        arap_from: 20
        area_preservation: true      # areaPreservation: C projected on the orthogonal matrices
        samples: 1000                # problemSizeInit: farthest-point samples per shape for the matching
        rigid: true                  # noRigid = false: rigid pre-alignment
        rigid_iterations: 20         # ours (ICP iterations; not a parameter of the release)
        rigid_starts: identity       # ours: ICP from the identity; principal_axes also tries the 4 PCA frames
        mcmc: true
        mcmc_proposals: 100          # numMCMC
        mcmc_k_min: 6                # initMCMC kMin: proposal deformations live in the first 6 functions
        mcmc_k_max: 20               # initMCMC kMax: surrogate shells k = 6..20; its C is kept fixed up to k = 20
        mcmc_spectral_weight: 1.5    # facFeat during the surrogate runs
        mcmc_eval_spectral_weight: 0.11   # facFeat when scoring a proposal
        mcmc_laplacian_weights: [0, 10]   # lambdaLapSet: Laplacian-commutativity weight drawn per proposal
        seed: 0                      # ours: the generator of the samples' starts and the proposals
