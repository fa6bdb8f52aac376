# K ablation on walker2d-medium-replay (CPU budget): value (M7) vs preference (M8) alignment.
include: table-base.yaml
datasets: [walker2d-medium-replay]
name: locomotion-cpu-ablation-walker2d-medium-replay-k
locomotion:
  methods: [eda-value, eda-preference]
sweep:
  k: [2, 4, 8, 16, 32]
ablation: k
