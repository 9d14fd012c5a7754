# @package _global_
# Beyond the paper (issue 13): LB ZoomOut, elastic ZoomOut, LB-then-elastic, hybrid ZoomOut (Bastian et al.,
# CVPR 2024), LB-then-hybrid and the automatic per-pair choice (AutoHybrid) on every dataset, all from the
# same initializer's LB map (each dataset's own: landmarks, or WKS descriptors where there are none).
# `elastic-bench-figure hybrid_all` runs each entry of figure.datasets (this file's settings plus the
# entry's overrides) into outputs/figures/hybrid_all/<entry>/ and publishes one datasets x methods table;
# `--quick` runs this file alone (the synthetic pairs) with figure.quick. The entries are a FIXED SUBSET of
# 32 pairs, chosen by list position, not by results (see figure.notes and results/hybrid_all/README.md):
# synthetic 2, cut spheres 3, caricature both, cat/lion, FAUST the first 10 test pairs, SCAPE the first 3
# reference pairs, TOSCA the first pair of each of the list's first three classes, SHREC'20 the first two
# pairs of each test set 1-4.
defaults:
  - override /dataset: synthetic
  - override /method: none

name: hybrid_all
refiner: {k_max: 100, step: 5}
methods:
  lb:
    - {basis: lb, init: "${init}"}
    - {basis: lb, refine: {_target_: elastic_bench.methods.refine.zoomout.ZoomOut, k_min: "${init.k}", k_max: "${refiner.k_max}", step: "${refiner.step}"}}
  elastic:   # from the initializer's LB vertex map, at its k
    - {basis: lb, init: "${init}"}
    - {basis: elastic, refine: {_target_: elastic_bench.methods.refine.zoomout.ZoomOut, k_min: "${init.k}", k_max: "${refiner.k_max}", step: "${refiner.step}"}}
  lb_then_elastic:
    - {basis: lb, init: "${init}"}
    - {basis: lb, refine: {_target_: elastic_bench.methods.refine.zoomout.ZoomOut, k_min: "${init.k}", k_max: 20, step: "${refiner.step}"}}
    - {basis: elastic, refine: {_target_: elastic_bench.methods.refine.zoomout.ZoomOut, k_min: 20, k_max: "${refiner.k_max}", step: "${refiner.step}"}}
  hybrid:   # (init.k, 0) -> (k_max, k_max), step functions an iteration, shared evenly
    - {basis: lb, init: "${init}"}
    - {basis: hybrid, refine: {_target_: elastic_bench.methods.refine.hybrid.HybridZoomOut, start: ["${init.k}", 0], end: ["${refiner.k_max}", "${refiner.k_max}"], step: "${refiner.step}"}}
  lb_then_hybrid:   # the hybrid paper's schedule: (20, 10) -> (k_max, k_max)
    - {basis: lb, init: "${init}"}
    - {basis: lb, refine: {_target_: elastic_bench.methods.refine.zoomout.ZoomOut, k_min: "${init.k}", k_max: 20, step: "${refiner.step}"}}
    - {basis: hybrid, refine: {_target_: elastic_bench.methods.refine.hybrid.HybridZoomOut, start: [20, 10], end: ["${refiner.k_max}", "${refiner.k_max}"], step: "${refiner.step}"}}
  auto:   # candidates = the lb, elastic and hybrid methods above, map for map (tests/test_hybrid.py)
    - {basis: lb, init: "${init}"}
    - basis: hybrid
      refine:
        _target_: elastic_bench.methods.refine.auto.AutoHybrid
        rule: combined
        candidates:
          lb: {_target_: elastic_bench.methods.refine.hybrid.HybridZoomOut, start: ["${init.k}", 0], end: ["${refiner.k_max}", 0], step: "${refiner.step}"}
          elastic: {_target_: elastic_bench.methods.refine.hybrid.HybridZoomOut, start: [0, "${init.k}"], end: [0, "${refiner.k_max}"], step: "${refiner.step}"}
          hybrid: {_target_: elastic_bench.methods.refine.hybrid.HybridZoomOut, start: ["${init.k}", 0], end: ["${refiner.k_max}", "${refiner.k_max}"], step: "${refiner.step}"}
figure:
  claim: >-
    hybrid paper: up to 15% lower mean geodesic error on non-isometric pairs than either basis alone;
    ours (issue 13): the hybrid or automatic method is within 2% of, or better than, the better of LB and
    elastic on every dataset
  quick: ["dataset.n_pairs=1", "refiner.k_max=30"]
  auto: {method: auto, candidates: [lb, elastic, hybrid]}
  scores: {cut_spheres: "mean_set_distance@creases", cat_lion: "mean_error@markers"}   # each dataset's own score
  datasets:   # entry -> overrides; a fixed documented subset, labelled a subset everywhere
    synthetic: []
    cut_spheres: ["dataset.kind=cut_spheres", "dataset.n_pairs=3", "dataset.source_vertices=1500",
                  "dataset.target_vertices=1800", "basis@bases.elastic=elastic", "refiner.k_max=60"]
    caricature: ["dataset=caricature", "pairs=[homerA__homerB,headA__headB]", "bases.elastic.bending_weight=1e-5"]   # both pairs
    cat_lion: ["dataset=cat_lion", "refiner.k_max=60"]
    faust_5k: ["dataset=faust_5k", "pairs=10", "refiner.k_max=50"]   # the first 10 of the 300 test pairs
    scape: ["dataset=scape", "pairs=3", "refiner.k_max=40"]           # mesh000 -> mesh052, 053, 054
    tosca_iso_5k: ["dataset=tosca_iso_5k", "pairs=[cat0__cat1,centaur0__centaur1,david0__david1]", "refiner.k_max=40"]
    # SHREC'20 (the first two lines of test sets 1-4, increasing non-isometry), Fig. 8's start: a 35 x 35 LB
    # descriptor map with its eight landmark ids (experiments/fig8_shrec20.yaml), unit area, scored at the
    # shared semantic ids (mean_error; mean_error@held_out: the ids that were not landmarks). init.k = 35 > 20,
    # so the LB-to-20 stage of lb_then_elastic / lb_then_hybrid stays at 35: it only turns the initializer's C_35
    # into a vertex map by Eq. 13 (the initializer converts by Eq. 14); lb_then_hybrid then starts the hybrid
    # code's (20, 10) schedule from that vertex map.
    shrec20: ["dataset=shrec20", "pairs=[giraffe_a__giraffe_b,elephant_a__elephant_b,dog__leopard,pig__leopard,camel_a__cow,dog__camel_a,rhino__elephant_a,cow__elephant_a]",
              "dataset.landmarks=[1,2,6,12,17,20,42,49]", "init=descriptors", "init.k=35", "init.landmarks=true",
              "refiner.k_max=60", "methods.lb_then_elastic.1.refine.k_max=35", "methods.lb_then_elastic.2.refine.k_min=35",
              "methods.lb_then_hybrid.1.refine.k_max=35"]
  notes:
    - "**A fixed subset**, not the full datasets: 32 pairs chosen by their place in each list, not by any result: synthetic 2 pairs, cut spheres 3, caricature both (homerA__homerB, headA__headB), cat/lion (its one pair), FAUST the first 10 test pairs, SCAPE the first 3 reference pairs (mesh000 to mesh052, 053, 054), TOSCA the first pair of each of the list's first three classes (cat0__cat1, centaur0__centaur1, david0__david1), SHREC'20 the first two pairs of each test set 1-4 (giraffe_a__giraffe_b, elephant_a__elephant_b; dog__leopard, pig__leopard; camel_a__cow, dog__camel_a; rhino__elephant_a, cow__elephant_a). A first pass of 22 pairs (FAUST 5, SHREC'20 one pair a set, caricature homer only) ran under the compute budget; the caricature head pair, FAUST pairs 6-10 and each SHREC'20 set's second pair were then added by the same list rule, before their results or the first pass's table were looked at. k_max per dataset as in figure.datasets; ZoomOut step 5 (hybrid: 5 functions an iteration in all) to fit the shared machine."
    - "SHREC'20: Fig. 8's start (a 35 x 35 LB descriptor map with eight landmark ids), k 35 -> 60, scored at all shared semantic ids (mean_error) and, in results.csv, at the ids that were not landmarks (mean_error@held_out). With init.k = 35 the LB-to-20 stage of lb_then_elastic and lb_then_hybrid stays at 35: it only converts the initializer's C_35 to a vertex map by Eq. 13 (the initializer uses Eq. 14), so there lb_then_elastic is elastic ZoomOut from that other start vertex map."
    - "All methods start from the same LB initializer map; `elastic` is elastic ZoomOut from that map at init.k (not a landmark map in the elastic basis)."
