# Is table.yaml's hopper-medium BDM fragile to any move of the alignment's size, or only to the
# alignment's? EDA value with table-layer-norm.yaml's recipe moves its weights by 2.9-3.1e-3 RMS
# (1.0-1.2e-3 with the anchor) and loses 10 points plainly either way
# (recipe/anchor-hopper-medium.yaml). Here the BDM is moved by EDA value's own per-parameter
# sizes, without and with the anchor, each in a random direction (`perturbation: alignment-sizes`: the alignment's
# magnitudes without its direction), and sampled plainly. If it also loses about 10 points, the
# row is fragile at this size and no alignment of it keeps the plain score; if it keeps the
# BDM's 41.2, the alignment's direction is what costs. 3 seeds x 10 episodes.
include: ../table-layer-norm.yaml
name: locomotion-cpu-diagnostic-hopper-medium-moves-layer-norm
datasets: [hopper-medium]
locomotion:
  methods: [eda-value]
  best_of: 1
  perturbation: alignment-sizes
sweep:
  align.anchor: [0.0, 1.0]
  eval_noise: [0, 1, 2, 3, 4]
