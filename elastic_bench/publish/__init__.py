"""Publications: paper figures, regression of error curves, the HTML report, comparisons across runs."""
