# Diagnostic for the hopper-medium-replay row: 15 Adam steps of the table's alignment (1e-4)
# ruin the BDM's plain samples (hopper-medium-replay-align-steps.yaml). Does any move of that
# size do so? Every parameter of the behavior BDM moved by e in a random direction, e around
# what 15 steps at 1e-4 can reach (at most 1.5e-3 per parameter), sampled plainly (best-of-1).
include: ../table-base.yaml
name: locomotion-cpu-diagnostic-hopper-medium-replay-random-moves
datasets: [hopper-medium-replay]
locomotion:
  methods: [best-of-n]
  best_of: 1
sweep:
  perturbation.random-signs: [0.0001, 0.0003, 0.001, 0.003, 0.01]
ablation: perturbation.random-signs
