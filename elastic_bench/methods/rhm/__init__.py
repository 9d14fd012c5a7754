"""Reversible Harmonic Maps (Ezuz, Solomon and Ben-Chen, ACM TOG 2019)."""
