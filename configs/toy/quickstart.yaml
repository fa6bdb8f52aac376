# The main job: all six toy tasks, behavior pretraining + EDA value alignment at one beta,
# TOY.md's metrics, the toy grid figure and table. About 3 minutes on two cores once built.
include: base.yaml
name: toy-quickstart
seeds: [0]
toy:
  # 100 steps fewer than base.yaml keeps the run under 3 minutes on two cores.
  pretrain: {steps: 1500}
