# Data-fraction ablation: the behavior model sees 1 %, 10 % or all of a 1M-sample dataset
# (nested subsets of one draw); alignment at beta = 0.3 on the quickstart budget.
include: ../toy/base.yaml
name: toy-ablation-data-fraction
tasks: [8gaussians, moons]
seeds: [0, 1]
sweep:
  data_fraction: [0.01, 0.1, 1.0]
report:
  toy_grid: false
  ablation: data_fraction
