"""The judge: geodesic distances, their self-check, the Kim et al. 2011 protocol, scores, residuals."""
