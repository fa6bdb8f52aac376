# Diagnostic for the hopper-medium row: both longer budgets together. A 5x longer BDM
# (hopper-medium-bdm-steps.yaml) samples at the data's level (52.5 plainly) but best-of-4 by
# the 20k-step critic halves that; a 5x longer critic (hopper-medium-critic-steps.yaml) stops
# best-of-4 from hurting the 5000-step BDM. This crosses the two (every cell but 25k x 100k
# comes from the cache).
include: ../table-base.yaml
name: locomotion-cpu-diagnostic-hopper-medium-longer-budget
datasets: [hopper-medium]
locomotion:
  methods: [iql-awr, best-of-n, eda-value]
sweep:
  pretrain.steps: [5000, 25000]
  critic.steps: [20000, 100000]
ablation: critic.steps
