# The matched tilt (docs/robust-alignment.md, align.matched_tilt: 1, beta = alpha x the alignment
# set's within-state Q standard deviation) on the halfcheetah-medium-replay row, against the
# table's beta 0.2. 3 seeds, the table's budget otherwise.
include: ../table-base.yaml
name: locomotion-cpu-recipe-matched-halfcheetah-medium-replay
datasets: [halfcheetah-medium-replay]
locomotion:
  methods: [best-of-n, eda-value]
sweep:
  align.matched_tilt: [0.0, 1.0]
  best_of: [1, 4]
