# @package _global_
# RHM (conf/method/rhm.yaml) started from the Fig. 7 initial map instead: the k = 20 LB functional map of
# WKS descriptors without landmarks (conf/init/descriptors_no_landmarks.yaml), for the sets without
# landmarks (FAUST, TOSCA). Self-contained; the RHM values are those of rhm.yaml.
methods:
  rhm_from_descriptors:
    - basis: lb
      init: {_target_: elastic_bench.methods.init.descriptors.DescriptorInit, k: 20, landmarks: false}
    - basis: lb   # unused by RHM (it reads the meshes); a stage names a basis
      refine:
        _target_: elastic_bench.methods.rhm.method.ReversibleHarmonicMaps
        dimension: 8
        samples: 500
        smacof_iterations: 100
        alpha: 5.0e-4
        beta: 5.0e-3
        growth: 100
        iterations_max: 200
        iterations_min: 20
        tolerance: 1.0e-9
        projection: precise
        neighbors: 4
        pin_landmarks: true
