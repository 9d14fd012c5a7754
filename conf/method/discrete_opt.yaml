# @package methods
# Discrete optimization with coupling and bijectivity terms (elastic_bench/methods/refine/discrete_opt.py) in
# the LB and the elastic basis, from the run's initializer and to the refiner's sizes, beside whatever other
# methods the run has: e.g. method=[elastic_vs_lb,discrete_opt]. refiner=discrete_opt swaps it into any
# other method instead.
lb_discrete:
  - {basis: lb, init: "${init}"}
  - basis: lb
    refine: {_target_: elastic_bench.methods.refine.discrete_opt.DiscreteOptimization, k_min: "${oc.select:refiner.k_min,null}", k_max: "${oc.select:refiner.k_max,100}", step: "${oc.select:refiner.step,1}"}
elastic_discrete:
  - {basis: elastic, init: "${init}"}
  - basis: elastic
    refine: {_target_: elastic_bench.methods.refine.discrete_opt.DiscreteOptimization, k_min: "${oc.select:refiner.k_min,null}", k_max: "${oc.select:refiner.k_max,100}", step: "${oc.select:refiner.step,1}"}
