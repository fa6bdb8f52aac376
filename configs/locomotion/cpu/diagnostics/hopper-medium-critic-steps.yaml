# Diagnostic for the hopper-medium row: is the critic's budget (20k IQL steps) why best-of-N
# by Q and EDA fall below the behavior model? Retrains IQL for 100k steps (5x; the reference is
# 1.5M) and reruns every method that uses Q; the 20k runs are the table's cached ones.
include: ../table-base.yaml
name: locomotion-cpu-diagnostic-hopper-medium-critic-steps
datasets: [hopper-medium]
locomotion:
  methods: [iql-awr, best-of-n, eda-value]
sweep:
  critic.steps: [20000, 100000]
ablation: critic.steps
