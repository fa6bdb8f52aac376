# The anchor (R1, docs/robust-alignment.md) against the paper's recipe on the hopper-medium-replay row
# of the table: EDA value at anchor weight 0 (the table's alignment) and 1, sampled plainly and
# best-of-4 by Q, beside best-of-n from the untouched BDM; 3 seeds, the table's budget.
include: ../table-base.yaml
name: locomotion-cpu-recipe-anchor-hopper-medium-replay
datasets: [hopper-medium-replay]
locomotion:
  methods: [best-of-n, eda-value]
sweep:
  align.steps: [15, 1500]
  align.anchor: [0.0, 1.0]
  best_of: [1, 4]
