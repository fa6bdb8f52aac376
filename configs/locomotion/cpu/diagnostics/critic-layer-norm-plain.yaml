# critic-layer-norm.yaml's EDA value sampled plainly (one action per step, no pick by Q), for
# issue 25's plain comparison with the BDM (results/locomotion-plain/). The same cache, so
# only the evaluations are new.
include: critic-layer-norm.yaml
name: locomotion-cpu-diagnostic-critic-layer-norm-plain
locomotion:
  methods: [eda-value]
  best_of: 1
