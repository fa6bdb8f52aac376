# The matched tilt (docs/robust-alignment.md) on the walker2d-medium-replay row: beta = alpha x
# the critic's within-state Q standard deviation among the alignment set's candidates (0.73 /
# 0.77 on seeds 0 / 1, `eda data inspect`), 3 x 0.75 = 2.25, against the table's beta 0.1.
# 3 seeds, the table's budget otherwise.
include: ../table-base.yaml
name: locomotion-cpu-recipe-matched-walker2d-medium-replay
datasets: [walker2d-medium-replay]
locomotion:
  methods: [best-of-n, eda-value]
sweep:
  align.beta: [0.1, 2.25]
  best_of: [1, 4]
