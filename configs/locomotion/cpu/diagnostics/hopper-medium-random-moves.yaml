# The hopper-medium-replay diagnostic of the same name (read its header) on hopper-medium,
# to see whether what it shows holds on a second dataset; same settings.
include: ../table-base.yaml
name: locomotion-cpu-diagnostic-hopper-medium-random-moves
datasets: [hopper-medium]
locomotion:
  methods: [best-of-n]
  best_of: 1
sweep:
  perturbation.random-signs: [0.0001, 0.0003, 0.001, 0.003, 0.01]
ablation: perturbation.random-signs
