# @package methods
# The initializer's map itself, unrefined: with init=file_map and dataset.maps=NAME it scores a
# dataset's published maps (e.g. BCICP's WKSini_direct, BIM), as the paper scores the maps it cites.
published:
  - {basis: lb, init: "${init}"}
