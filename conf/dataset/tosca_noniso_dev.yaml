# TOSCA non-isometric pairs of the BCICP dataset (Ren et al. 2018): gorilla, man, woman, ~5000 vertices,
# ground truth valid across the classes; 79 pairs (the set's other 16 are held out of any tuning, outside
# the repository). The published WKSini_direct maps are the pairs' initial maps (init=file_map starts from
# them); dataset.maps=WKSini_direct_BCICP (or SEGini_direct_BCICP, PMF_hk, BIM) with method=published scores
# a published method's maps.
defaults:
  - bcicp
  - _self_
root: ${data_root}/tosca_noniso_dev
maps: WKSini_direct
name: tosca_noniso_dev
