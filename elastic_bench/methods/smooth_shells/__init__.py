"""Smooth Shells (Eisenberger, Laehner and Cremers, CVPR 2020)."""
