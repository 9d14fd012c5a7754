"""The application: config schema, runner, per-pair store, shards and merge, run outputs."""
