"""The Hydra configs, installed as the package ``elastic_bench._conf`` (see ``elastic_bench.core.paths``)."""
