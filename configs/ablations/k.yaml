# K ablation, value loss (M7) against the preference loss (M8), beta = 0.3, quickstart budget.
# The paper claims M7 wins and the gap grows with K.
include: ../toy/base.yaml
name: toy-ablation-k
tasks: [8gaussians, moons]
seeds: [0, 1]
sweep:
  k: [2, 4, 8, 16, 32]
  align.loss: [value, preference]
report:
  toy_grid: false
  ablation: k
