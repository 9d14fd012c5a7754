"""Geometry and spectral algebra: meshes, operators, the basis type, functional-map algebra, conversions, nearest neighbours, sparse factorizations, validation, correspondences."""
