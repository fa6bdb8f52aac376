# Diagnostic for the hopper-medium-replay row, beside hopper-medium-replay-random-moves.yaml:
# the value alignment after 15, 150 and 1500 steps, as trained and as the behavior BDM moved
# by the alignment's own per-parameter sizes in random directions (its magnitudes without its
# direction), sampled plainly (best-of-1).
include: ../table-base.yaml
name: locomotion-cpu-diagnostic-hopper-medium-replay-alignment-sizes
datasets: [hopper-medium-replay]
locomotion:
  methods: [eda-value]
  best_of: 1
sweep:
  align.steps: [15, 150, 1500]
  perturbation: [none, alignment-sizes]
