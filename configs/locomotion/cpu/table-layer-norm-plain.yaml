# table-layer-norm.yaml's best-of-n and EDA models sampled plainly (one action per step, no
# pick by Q), as table-plain.yaml is for table.yaml: issue 25's plain line compares EDA with its
# own behavior model. The same cache, so only the evaluations are new (and EDA preference's
# alignments, where table-layer-norm.yaml has not yet run the row). Report:
# results/locomotion-layer-norm-plain/.
include: table-layer-norm.yaml
name: locomotion-layer-norm-plain
locomotion:
  methods: [best-of-n, eda-value, eda-preference]
  best_of: 1
