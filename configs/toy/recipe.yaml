# The robust recipe's toy line (issue 25): the full toy budget (full.yaml) with the weight
# average of the aligned weights (ema 0.995, docs/robust-alignment.md), at beta 1 and for the
# sharper target mu exp(e / 0.3) written in the (alpha / beta, 1) form, alpha 1/0.3 and beta 1,
# which has no time bias at t > 0 (configs/toy/diagnostics/small-beta-exact-tilt.yaml). The
# matched tilt is for critic labels, so toys set the tilt directly. Criterion: aligned TV to
# the target at most the behavior model's TV to the data + 0.05.
include: full.yaml
name: toy-recipe
toy:
  align: {ema: 0.995}
sweep:
  align.beta: [1.0]
  align.alpha: [1.0, 3.3333333333333335]
