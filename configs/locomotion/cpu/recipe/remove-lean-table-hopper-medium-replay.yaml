# recipe/remove-lean-rows.yaml on hopper-medium-replay at the table's budget (BDM 5000 steps,
# the table's critic; recipe/table.yaml's runs), where best-of-4 by Q without its lean scores
# 30.4 against 16.9 by Q and 9.2 plainly (diagnostics/remove-lean-table.yaml). EDA value with
# the recipe and the critic's lean removed from its labels and its pick, plain and best-of-4.
# 3 seeds x 10 episodes.
include: table-base.yaml
name: locomotion-cpu-recipe-remove-lean-table-hopper-medium-replay
datasets: [hopper-medium-replay]
locomotion:
  methods: [best-of-n, eda-value]
  remove_critic_lean: true
sweep:
  best_of: [1, 4]
