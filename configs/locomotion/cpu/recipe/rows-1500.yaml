# The recipe at the table's alignment budget: half the matched tilt (matched_tilt 0.5), the
# weight average (ema 0.995) and 1500 steps, as the table's alignment stage costs now, on the
# four rows of issue 25. Question: does the table fit its 5-hour budget with the recipe, i.e.
# does 1500 steps keep what 6000 steps (rows.yaml) gives? 3 seeds, the table's budget otherwise.
include: ../table-base.yaml
name: locomotion-cpu-recipe-rows-1500
datasets: [hopper-medium-replay, hopper-medium, walker2d-medium-replay, halfcheetah-medium-replay]
locomotion:
  methods: [best-of-n, eda-value]
  align: {ema: 0.995, matched_tilt: 0.5, steps: 1500}
sweep:
  best_of: [1, 4]
