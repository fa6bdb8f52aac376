# Diagnostic for the hopper-medium row: the behavior BDM acting with best-of-N by Q for
# N = 1 (plain sampling, no critic), 4 (the table's) and 16, to separate the BDM's own quality
# from the critic's ranking. Reuses the table's cached models.
include: ../table-base.yaml
name: locomotion-cpu-diagnostic-hopper-medium-best-of
datasets: [hopper-medium]
locomotion:
  methods: [best-of-n, eda-value]
sweep:
  best_of: [1, 4, 16]
ablation: best_of
