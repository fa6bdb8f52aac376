# K ablation on hopper-medium (CPU budget): value (M7) vs preference (M8) alignment.
include: table-base.yaml
datasets: [hopper-medium]
name: locomotion-cpu-ablation-hopper-medium-k
locomotion:
  methods: [eda-value, eda-preference]
sweep:
  k: [2, 4, 8, 16, 32]
ablation: k
