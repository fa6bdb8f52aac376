# Issue 25's toy line for the sharper target mu exp(e / 0.3): sharp-target-long.yaml and
# sharp-target-times.yaml found the aligned field right at small times and 1.7-2.5x the tilt's
# size at t > 0.8, and showed that the large times must be trained, not skipped. The anchor (R1)
# holds pi's clean-action prediction to mu's; in eps units its weight is sigma_t^2 / alpha_t^2,
# so it acts mostly at large times. At weight 1 it stopped the toy alignment (anchor.yaml, gap
# closed 0.02-0.21). Hypothesis: a weight 10-100x smaller damps the large-time overshoot and
# leaves the small-time field free, so the TV to the target falls. Refuted if it does not fall
# below anchor 0's on most tasks. recipe.yaml's target (alpha 1/0.3, beta 1) and weight
# average, 1000 steps, seed 0, as sharp-target-long; anchor 0 is the same run's control.
# First run (0, 0.01, 0.1): 0.01 lowered the TV on 4 of 6 tasks and cut the move at t > 0.8
# below the tilt's own (0.1-0.4x it), 0.1 raised the TV on all six; 0.001 and 0.003 were added
# after it, to find where the large-time move matches the tilt's.
include: recipe-8k.yaml
seeds: [0]
name: toy-diagnostic-sharp-target-anchor
toy:
  align: {steps: 1000}  # recipe.yaml's steps before the anchor
sweep:
  align.beta: [1.0]
  align.alpha: [3.3333333333333335]
  align.anchor: [0.0, 0.001, 0.003, 0.01, 0.1]
