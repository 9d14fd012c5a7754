# k x k functional map aligning the basis functions at the dataset's landmark pairs (Eq. 15).
# Optional: align: deltas (align the landmarks' delta functions, what Eq. 13 compares; the same as the
# default "values" for orthonormal bases), e.g. init.align=deltas (experiments/fig4_shrec07.yaml).
_target_: elastic_bench.methods.init.landmarks.LandmarkInit
k: 5
regularized: true        # vertex map by Eq. 13 (false: Eq. 16)
align: values
