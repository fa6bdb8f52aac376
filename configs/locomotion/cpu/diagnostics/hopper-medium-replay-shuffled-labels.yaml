# Diagnostic for the hopper-medium-replay row, beside hopper-medium-replay-alignment-sizes.yaml:
# the value alignment with the critic's labels shuffled among each state's 16 candidates, so
# the loss keeps its form and its targets' sharpness but carries nothing from the critic.
# If it ruins the BDM's plain samples as fast as the real labels do, the optimisation does it,
# not the critic.
include: ../table-base.yaml
name: locomotion-cpu-diagnostic-hopper-medium-replay-shuffled-labels
datasets: [hopper-medium-replay]
locomotion:
  methods: [eda-value]
  best_of: 1
  shuffled_labels: true
sweep:
  align.steps: [15, 150, 1500]
ablation: align.steps
