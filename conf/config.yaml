# elastic-bench: dataset x bases x method (init -> refiners) -> geodesic errors.
# Every key is checked: a misspelled key is an error that names it.
defaults:
  - run_schema
  - _self_
  - basis@bases.lb: lb
  - basis@bases.elastic: elastic
  - basis@bases.hybrid: hybrid   # built from the two above (their cached bases), only when a method uses it
  - init: landmarks
  - refiner: zoomout
  - method: [elastic_vs_lb, lb_then_elastic]   # LB and elastic ZoomOut, and LB-then-elastic
  - eval: default
  - geodesics: heat   # mounted at eval.geodesics; the judge: heat (intrinsic Delaunay), exact, dijkstra, ...
  - dataset: synthetic   # after init: a dataset config may choose the initializer that suits it
  - experiments: null    # last: an experiment file overrides everything above

name: default            # names the output folder: outputs/<name>/<overrides> (no overrides: outputs/<name>/defaults)
data_root: ${eb.data_root:}   # $ELASTIC_BENCH_DATA, else ../shared/data beside the checkout
pairs: null              # null: all pairs; an int N: the first N; a list of pair names
shard: null              # pair shard I of shard_count N (0-based): every N-th selected pair from I; see README Sweeps
shard_count: null
threads: auto            # BLAS threads per job; auto = cores / parallel jobs
fail_on_error: true      # a failed pair makes the job exit non-zero (after all other pairs ran)
cache:
  enabled: true
  dir: null              # null: $ELASTIC_BENCH_CACHE/bases (default ~/.cache/elastic_bench/bases)
report:
  html: true             # report/index.html: interactive curves, tables, 3D pair pages (offline)
  max_faces: 3000        # faces per mesh in the report's 3D viewers (decimated beyond)

hydra:
  help:
    app_name: elastic-bench
  callbacks:   # the output folder, made first (one line if it cannot be); report/index.html at the end of every run and sweep (report.html=false: none)
    output_folders:
      _target_: elastic_bench.app.sweep.OutputFolders
    html_report:
      _target_: elastic_bench.publish.html.callback.HtmlReport
  run:   # the overrides, bounded: paths reduced to their last component + hash, long names cut + hash
    dir: outputs/${name}/${eb.run_dirname:${hydra.overrides.task},${hydra.job.config.override_dirname.exclude_keys}}
  output_subdir: ${eb.hydra_subdir:${shard},${shard_count}}   # shards of one run: shards/I-of-N/.hydra
  sweep:   # one folder per sweep, named by its own overrides (the same sweep again resumes there): multirun/<name>/<sweep overrides>/<job overrides>
    dir: multirun/${name}/${eb.sweep_dirname:${hydra.overrides.task},${hydra.job.config.override_dirname.exclude_keys}}
    subdir: ${eb.run_dirname:${hydra.overrides.task},${hydra.job.config.override_dirname.exclude_keys}}
  job:
    chdir: false
    config:
      override_dirname:
        exclude_keys: [experiments, name, data_root, threads, cache.dir, cache.enabled, hydra/launcher, fail_on_error, report.html, report.max_faces, shard, shard_count]
