# The paper's Fig. 5a at the CPU budget (issue 28): EDA value with the recipe, QGPO and IQL-AWR
# when only 1 %, 10 % or 100 % of the states are Q-labelled. Every method sees the same
# labelled states: EDA aligns and QGPO fits its energy model on their K = 16 candidates, and
# AWR fits its policy to their dataset actions (`awr_on_labelled_states`). The behavior BDM and
# the critic are trained on every transition, as in the paper. Two datasets, 3 seeds, the
# recipe table's budget otherwise; the relative figure puts each method's score over its own
# full-data score beside the 95 % line.
include: table-base.yaml
name: locomotion-cpu-recipe-data-efficiency
datasets: [hopper-medium-replay, halfcheetah-medium-replay]
locomotion:
  methods: [iql-awr, qgpo, eda-value]
  awr_on_labelled_states: true
sweep:
  alignment_fraction: [0.01, 0.1, 1.0]
ablation: alignment_fraction
