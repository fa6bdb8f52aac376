# The matched tilt (docs/robust-alignment.md) on the hopper-medium-replay row: beta = alpha x
# the critic's within-state Q standard deviation among the alignment set's candidates (1.02
# here, `eda data inspect`), so alpha / beta = 1 / std, about best-of-4's own tilt; without and
# with a light anchor (R1). 3 seeds, the table's budget otherwise.
include: ../table-base.yaml
name: locomotion-cpu-recipe-matched-hopper-medium-replay
datasets: [hopper-medium-replay]
locomotion:
  methods: [best-of-n, eda-value]
dataset_overrides:
  hopper-medium-replay: {align: {beta: 3.0}}
sweep:
  align.anchor: [0.0, 0.1]
  best_of: [1, 4]
