# The anchor (R1, docs/robust-alignment.md) against the paper's recipe on the hopper-medium row
# of the table: EDA value at anchor weight 0 (the table's alignment) and 1, sampled plainly and
# best-of-4 by Q, beside best-of-n from the untouched BDM; 3 seeds, the table's budget.
include: ../table.yaml
name: locomotion-cpu-recipe-anchor-hopper-medium
datasets: [hopper-medium]
locomotion:
  methods: [best-of-n, eda-value]
sweep:
  align.anchor: [0.0, 1.0]
  best_of: [1, 4]
