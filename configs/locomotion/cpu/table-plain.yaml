# table.yaml's best-of-n and EDA models sampled plainly (one action per step, no pick by Q):
# issue 25's lines compare EDA with its own behavior model both plainly and at best-of-4. The
# same cache, so only the evaluations are new. Report: results/locomotion-plain/.
include: table.yaml
name: locomotion-plain
locomotion:
  methods: [best-of-n, eda-value, eda-preference]
  best_of: 1
