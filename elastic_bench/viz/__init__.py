"""Drawing: mesh renders and error-curve plots."""
