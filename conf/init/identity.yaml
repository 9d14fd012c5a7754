# The identity functional map of size k.
_target_: elastic_bench.methods.init.identity.IdentityInit
k: 5
regularized: true        # vertex map by Eq. 13 (false: Eq. 16)
