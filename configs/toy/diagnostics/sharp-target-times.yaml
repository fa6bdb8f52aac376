# Issue 25's toy line for the sharper target mu exp(e / 0.3): sharp-target-long.yaml found the
# aligned field right at small times and 1.7-2.5x the tilt's size at t > 0.8, in a direction
# 0.35-0.7 from the tilt's. Does aligning only below a time help? max_time 0.8 and 0.5 draw the
# alignment's diffusion times from U(0, max_time), so pi keeps mu's field above it. Refuted if
# the TV to the target does not fall; it may also rise, since the tilt's own field at large
# times sets how mass divides between the modes. recipe.yaml's target (alpha 1/0.3, beta 1)
# and weight average, 1000 steps, seed 0, as sharp-target-long.
include: recipe-8k.yaml
seeds: [0]
name: toy-diagnostic-sharp-target-times
toy:
  align: {anchor: 0.0, steps: 1000}  # recipe.yaml before the anchor
sweep:
  align.beta: [1.0]
  align.alpha: [3.3333333333333335]
  align.max_time: [1.0, 0.8, 0.5]
