# The BCICP collections' own initial maps (Ren et al. 2018): projected WKS, descriptor and Laplacian
# commutativity, and the orientation term; mode: direct (orientation-preserving, WKSini_direct) or
# symmetric (reversing, WKSini_symm). Values of the authors' release (README, example scripts): k = 50,
# 100 energies with every 20th kept (TOSCA; every 10th on FAUST), weights a/b/c = 0.1/1/0.1, beta = 0.1.
# Checked against the published maps by python -m elastic_bench.publish.orientation_check.
_target_: elastic_bench.methods.init.descriptors.OrientedDescriptorInit
k: 50
mode: direct
n_energies: 100
energy_step: 20
a: 0.1
b: 1.0
c: 0.1
beta: 0.1
