#!/bin/bash
# The candidate maps of results/beyond_zoomout/auto_choice: each entry of experiments/hybrid_all.yaml figure.datasets
# (its settings and the entry overrides, as elastic-bench-figure hybrid_all runs them) without the auto method (its
# map is one of lb, elastic, hybrid), into outputs/auto_choice/hybrid_all/<entry>/ (a rerun skips finished pairs).
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 ELASTIC_BENCH_DATA=/work/shared/data
cd "$(dirname "$0")/../../.."  # the repository root
echo "== synthetic $(date -u)"; nice -n 5 .venv/bin/elastic-bench experiments=hybrid_all '~methods.auto'  hydra.run.dir=outputs/auto_choice/hybrid_all/synthetic || echo "FAILED synthetic"
echo "== cut_spheres $(date -u)"; nice -n 5 .venv/bin/elastic-bench experiments=hybrid_all '~methods.auto' dataset.kind=cut_spheres dataset.n_pairs=3 dataset.source_vertices=1500 dataset.target_vertices=1800 basis@bases.elastic=elastic refiner.k_max=60 hydra.run.dir=outputs/auto_choice/hybrid_all/cut_spheres || echo "FAILED cut_spheres"
echo "== caricature $(date -u)"; nice -n 5 .venv/bin/elastic-bench experiments=hybrid_all '~methods.auto' dataset=caricature 'pairs=[homerA__homerB,headA__headB]' bases.elastic.bending_weight=1e-5 hydra.run.dir=outputs/auto_choice/hybrid_all/caricature || echo "FAILED caricature"
echo "== cat_lion $(date -u)"; nice -n 5 .venv/bin/elastic-bench experiments=hybrid_all '~methods.auto' dataset=cat_lion refiner.k_max=60 hydra.run.dir=outputs/auto_choice/hybrid_all/cat_lion || echo "FAILED cat_lion"
echo "== scape $(date -u)"; nice -n 5 .venv/bin/elastic-bench experiments=hybrid_all '~methods.auto' dataset=scape pairs=3 refiner.k_max=40 hydra.run.dir=outputs/auto_choice/hybrid_all/scape || echo "FAILED scape"
echo "== tosca_iso_5k $(date -u)"; nice -n 5 .venv/bin/elastic-bench experiments=hybrid_all '~methods.auto' dataset=tosca_iso_5k 'pairs=[cat0__cat1,centaur0__centaur1,david0__david1]' refiner.k_max=40 hydra.run.dir=outputs/auto_choice/hybrid_all/tosca_iso_5k || echo "FAILED tosca_iso_5k"
echo "== shrec20 $(date -u)"; nice -n 5 .venv/bin/elastic-bench experiments=hybrid_all '~methods.auto' dataset=shrec20 'pairs=[giraffe_a__giraffe_b,elephant_a__elephant_b,dog__leopard,pig__leopard,camel_a__cow,dog__camel_a,rhino__elephant_a,cow__elephant_a]' 'dataset.landmarks=[1,2,6,12,17,20,42,49]' init=descriptors init.k=35 init.landmarks=true refiner.k_max=60 methods.lb_then_elastic.1.refine.k_max=35 methods.lb_then_elastic.2.refine.k_min=35 methods.lb_then_hybrid.1.refine.k_max=35 hydra.run.dir=outputs/auto_choice/hybrid_all/shrec20 || echo "FAILED shrec20"
echo "== faust_5k $(date -u)"; nice -n 5 .venv/bin/elastic-bench experiments=hybrid_all '~methods.auto' dataset=faust_5k pairs=10 refiner.k_max=50 hydra.run.dir=outputs/auto_choice/hybrid_all/faust_5k || echo "FAILED faust_5k"
echo "== done $(date -u)"
