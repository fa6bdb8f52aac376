# Data-fraction ablation on walker2d-medium-replay (CPU budget): 1 / 10 / 100 % of the states get Q-labelled
# candidates for alignment; the behavior model and critic see all data.
include: table-base.yaml
datasets: [walker2d-medium-replay]
name: locomotion-cpu-ablation-walker2d-medium-replay-fraction
locomotion:
  methods: [eda-value]
sweep:
  alignment_fraction: [0.01, 0.1, 1.0]
ablation: alignment_fraction
