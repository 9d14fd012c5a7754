# The descriptor initializer without landmarks (WKS only): the default of the datasets that have none
# (the BCICP sets faust_5k and tosca_iso_5k, scape, shrec07, faust_registrations).
defaults:
  - descriptors
  - _self_

landmarks: false
