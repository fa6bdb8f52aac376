# beta ablation on two toy tasks at the quickstart budget: TV to the reweighted target and
# the share of the mean-energy gap closed, mean ± std over three seeds.
include: ../toy/base.yaml
name: toy-ablation-beta
tasks: [8gaussians, moons]
seeds: [0, 1, 2]
sweep:
  align.beta: [0.03, 0.1, 0.3, 1.0, 3.0]
report:
  toy_grid: false
  ablation: align.beta
