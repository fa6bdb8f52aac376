# Diagnostic for the hopper-medium-replay row: the table's alignment (Adam 1e-4) ruins the
# BDM's plain samples within 15 steps (hopper-medium-replay-align-steps.yaml). The same 15 and
# 150 steps at Adam 1e-5 and 1e-6, sampled plainly (best-of-1), to see how fast a smaller step
# does the same.
include: ../table-base.yaml
name: locomotion-cpu-diagnostic-hopper-medium-replay-align-lr
datasets: [hopper-medium-replay]
locomotion:
  methods: [eda-value]
  best_of: 1
sweep:
  align.learning_rate: [0.000001, 0.00001]
  align.steps: [15, 150]
ablation: align.steps
