# data-efficiency.yaml (the paper's Fig. 5a: EDA value with the recipe, QGPO and IQL-AWR with
# 1 %, 10 % or 100 % of the states Q-labelled, every method on the same labelled states) at
# table-100k.yaml's budget: behavior models at Adam 3e-3 without dropout, IQL 100k, the
# critic's lean removed from EDA's labels and pick. Two datasets, 3 seeds.
include: table-100k.yaml
name: locomotion-cpu-recipe-data-efficiency-100k
datasets: [hopper-medium-replay, halfcheetah-medium-replay]
locomotion:
  methods: [iql-awr, qgpo, eda-value]
  awr_on_labelled_states: true
sweep:
  alignment_fraction: [0.01, 0.1, 1.0]
ablation: alignment_fraction
