# Value (M7) against preference (M8) alignment over K with the robust recipe on the
# hopper-medium-replay row (issue 25): the matched tilt held at beta 3 for every K (the
# within-state Q std is 1.02 at K = 16), ema 0.995, 6000 steps. Evaluated as the table is, with
# best-of-4 by Q. 3 seeds, the table's budget otherwise.
include: ../table-base.yaml
name: locomotion-cpu-recipe-k-hopper-medium-replay
datasets: [hopper-medium-replay]
locomotion:
  methods: [eda-value, eda-preference]
  align: {ema: 0.995, steps: 6000}
dataset_overrides:
  hopper-medium-replay: {align: {beta: 3.0}}
sweep:
  k: [4, 8, 16]
ablation: k
