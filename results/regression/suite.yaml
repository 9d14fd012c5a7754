# CI regression suite: `elastic-bench-regress check` runs each member and compares its curves with the
# baselines in results/regression/<member>/; `elastic-bench-regress update` rewrites them.
# A member is a list of elastic-bench overrides, or {experiment: NAME} for a paper experiment's quick variant.
runs:
  synthetic: []
  fig2_creases: {experiment: fig2_creases}
  fig5_caricature: {experiment: fig5_caricature}
  fig6_cat_lion: {experiment: fig6_cat_lion}
  fig7_faust: {experiment: fig7_faust}
  fig7_faust_step5: {experiment: fig7_faust_step5}   # approximate variants of Fig. 7 (issue 14, item 6)
  fig7_faust_fast: {experiment: fig7_faust_fast}
  fig9_vector_vs_projected: {experiment: fig9_vector_vs_projected}
  fig4_qualitative: {experiment: fig4_qualitative}
  fig4_shrec07: {experiment: fig4_shrec07}
  fig10_regularization: {experiment: fig10_regularization}
  fig8_shrec20: {experiment: fig8_shrec20}
  hybrid_all: {experiment: hybrid_all}   # its --quick variant: the synthetic pair, k 30 (issue 13)
