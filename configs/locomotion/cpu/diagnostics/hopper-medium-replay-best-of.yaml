# Diagnostic for the hopper-medium-replay row, the one where best-of-4 by Q is above diffusion
# BC: the behavior BDM and EDA value acting with best-of-N by Q for N = 1 (plain sampling, no
# critic), 4 (the table's) and 16. Reuses the table's cached models (evaluations only).
include: ../table-base.yaml
name: locomotion-cpu-diagnostic-hopper-medium-replay-best-of
datasets: [hopper-medium-replay]
locomotion:
  methods: [best-of-n, eda-value]
sweep:
  best_of: [1, 4, 16]
ablation: best_of
