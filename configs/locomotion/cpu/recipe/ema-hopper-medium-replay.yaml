# The moving average of the aligned weights (R2, docs/robust-alignment.md) and a longer
# alignment, at the matched tilt (beta 3 = alpha x the within-state Q std of 1.02) on the
# hopper-medium-replay row. Hypothesis: after 1500 steps the matched alignment has moved only a
# third of the tilt's way at small times (0.18 against 0.54) with cosine 0.54, so more steps
# move it further, and averaging the iterates (decay 0.995, a 200-step window, chosen before
# any run) removes the minibatch-noise part of the move. 3 seeds, the table's budget otherwise.
include: ../table-base.yaml
name: locomotion-cpu-recipe-ema-hopper-medium-replay
datasets: [hopper-medium-replay]
locomotion:
  methods: [best-of-n, eda-value]
dataset_overrides:
  hopper-medium-replay: {align: {beta: 3.0}}
sweep:
  align.ema: [0.0, 0.995]
  align.steps: [1500, 6000]
  best_of: [1, 4]
