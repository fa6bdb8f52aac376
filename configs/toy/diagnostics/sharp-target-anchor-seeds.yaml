# sharp-target-anchor.yaml found, on seed 0, that anchor 0.001 meets issue 25's toy criterion
# (aligned TV to the target at most the behavior model's TV to the data + 0.05) for the sharper
# target mu exp(e / 0.3) on 3 of 6 tasks, against 1 of 6 without the anchor, and that it cuts
# the large-time overshoot to 0.6-0.8x the tilt's own move. Does that hold on seeds 1 and 2,
# and does the anchor keep beta 1's result (5 of 6 with recipe.yaml)? recipe.yaml (full toy
# budget, weight average 0.995) at alpha 1 (beta 1's target) and alpha 1/0.3 (the sharper
# target), anchor 0 and 0.001, seeds 0-2. Refuted if the anchor's TV is not below anchor 0's on
# most tasks and seeds at the sharper target, or if it breaks beta 1.
include: recipe-8k.yaml
seeds: [0, 1, 2]
name: toy-diagnostic-sharp-target-anchor-seeds
toy:
  align: {steps: 1000}  # recipe.yaml's steps before the anchor
sweep:
  align.beta: [1.0]
  align.alpha: [1.0, 3.3333333333333335]
  align.anchor: [0.0, 0.001]
