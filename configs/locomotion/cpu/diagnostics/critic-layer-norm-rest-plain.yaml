# critic-layer-norm-rest.yaml's EDA value sampled plainly (one action per step, no pick by Q),
# for issue 25's plain comparison with the BDM. The same cache, so only the evaluations are
# new; a row per sitting with `--datasets`, as its parent.
include: critic-layer-norm-rest.yaml
name: locomotion-cpu-diagnostic-critic-layer-norm-rest-plain
locomotion:
  methods: [eda-value]
  best_of: 1
