# The hopper-medium-replay diagnostic of the same name (read its header) on hopper-medium,
# to see whether what it shows holds on a second dataset; same settings.
include: ../table-base.yaml
name: locomotion-cpu-diagnostic-hopper-medium-behavior-cloning
datasets: [hopper-medium]
locomotion:
  methods: [eda-value]
  best_of: 1
  finetune: behavior-cloning
sweep:
  align.steps: [15, 150, 1500]
ablation: align.steps
