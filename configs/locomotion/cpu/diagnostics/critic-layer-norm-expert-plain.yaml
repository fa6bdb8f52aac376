# critic-layer-norm-expert.yaml's EDA value sampled plainly (one action per step, no pick by
# Q), for issue 25's plain comparison with the BDM. The same cache, so only the evaluations are
# new.
include: critic-layer-norm-expert.yaml
name: locomotion-cpu-diagnostic-critic-layer-norm-expert-plain
locomotion:
  methods: [eda-value]
  best_of: 1
