"""Per-pair comparison of this subset run with the committed results/fig7_faust_wks rows of the same pairs (prints the README's checks)."""
import sys
import pandas as pd
new = pd.read_csv(sys.argv[1])              # results/smooth_shells_fig7_subset/results.csv
old = pd.read_csv(sys.argv[2])              # results/fig7_faust_wks/results.csv (committed)
cols = ["pair", "method", "mean_error", "median_error", "mean_error_symmetric_aware", "median_error_symmetric_aware"]
merged = new[cols].merge(old[cols], on=["pair", "method"], how="left", suffixes=("", "_committed"))
merged.to_csv(sys.argv[3], index=False)     # committed_rows.csv
for method, g in merged.groupby("method"):
    line = f"{method:14s} pairs {len(g):3d}  mean {g.mean_error.mean():.4f}  median-of-medians {g.median_error.median():.4f}"
    if g.mean_error_committed.notna().all():
        line += (f"  committed mean {g.mean_error_committed.mean():.4f}  |recomputed - committed| max "
                 f"{(g.mean_error - g.mean_error_committed).abs().max():.4f} (equal within 1e-3 on "
                 f"{((g.mean_error - g.mean_error_committed).abs() < 1e-3).sum()} pairs)")
    print(line)
wide = merged.pivot(index="pair", columns="method", values="median_error")
for t in (0.02, 0.03, 0.05):
    print(f"pairs with median error < {t}: " + ", ".join(f"{m} {(wide[m] < t).mean():.0%}" for m in wide.columns))
wide_sym = merged.pivot(index="pair", columns="method", values="median_error_symmetric_aware")
for t in (0.02, 0.03, 0.05):
    print(f"pairs with symmetry-aware median < {t}: " + ", ".join(f"{m} {(wide_sym[m] < t).mean():.0%}" for m in wide_sym.columns))
mean = merged.pivot(index="pair", columns="method", values="mean_error")
if {"smooth_shells", "elastic"} <= set(mean.columns):
    print(f"SmoothShells lower mean error than elastic on {(mean.smooth_shells < mean.elastic).sum()} of {len(mean)} pairs; "
          f"than ZoomOut on {(mean.smooth_shells < mean.zoomout).sum()}")
