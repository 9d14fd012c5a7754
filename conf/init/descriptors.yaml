# LB functional map from WKS descriptors, landmarks and Laplacian commutativity (paper Sec. 5.2).
_target_: elastic_bench.methods.init.descriptors.DescriptorInit
k: 20
n_descriptors: 100       # WKS energies
k_descriptors: 128       # LB functions the descriptors are computed from
landmarks: true          # also WKS at the dataset's landmarks
subsample_step: 5        # keep every 5th descriptor
w_descr: 1.0             # pyFM's energy weights: descriptor preservation,
w_lap: 1.0e-2            #   Laplacian commutativity,
w_dcomm: 1.0e-1          #   descriptor commutativity,
w_orient: 0.0            #   orientation term (Ren et al. 2018; conf/init/descriptors_oriented.yaml)
orient_reversing: false
