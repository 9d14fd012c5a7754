# A vertex map read from a file (path: null uses the dataset's own initial map, e.g. cat/lion).
_target_: elastic_bench.methods.init.file_map.FileMapInit
path: null
index_base: 0
