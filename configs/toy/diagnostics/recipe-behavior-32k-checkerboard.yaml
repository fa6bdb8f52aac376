# recipe-behavior-32k.yaml: from 32,000-step BDMs the toy recipe misses the sharper target on
# checkerboard (seed 0: 0.128 against 0.113), with arcs in the aligned column that its behavior
# model does not draw. At recipe.yaml's budget a BDM fitted to that target directly reaches it at
# 0.090 (target-pretrained-seeds.yaml), so the net can draw it. At small times the aligned
# field's move has the tilt's size (0.540 against 0.542 at t < 0.2, seed 0) but an error of 37 %
# of it (cosine 0.93). Hypothesis: the alignment is short of steps from the sharper-fitting
# BDM, as it was from the 8000-step BDM (4000 -> 8000 steps: 0.164 -> 0.146,
# sharp-target-checkerboard.yaml). Run only if checkerboard misses on recipe-behavior-32k's
# 3-seed mean. 16,000 anchored steps, seeds 0-2, the 32,000-step BDMs from the cache. Refuted if
# the 3-seed mean stays above the criterion (the BDMs' mean TV to the data + 0.05), or the
# small-time error falls by less than a tenth of itself.
include: recipe-behavior-32k.yaml
tasks: [checkerboard]
name: toy-diagnostic-recipe-behavior-32k-checkerboard
toy:
  align: {steps: 16000}
sweep:
  align.beta: [1.0]
  align.alpha: [3.3333333333333335]
