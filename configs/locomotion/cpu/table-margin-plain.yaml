# table-margin.yaml's best-of-n and EDA models sampled plainly (one action per step, no pick by
# Q), as table-layer-norm-plain.yaml is for table-layer-norm.yaml: issue 25's plain line
# compares EDA with its own behavior model. The same cache, so only the evaluations are new.
# Report: results/locomotion-margin-plain/.
include: table-margin.yaml
name: locomotion-margin-plain
locomotion:
  methods: [best-of-n, eda-value, eda-preference]
  best_of: 1
