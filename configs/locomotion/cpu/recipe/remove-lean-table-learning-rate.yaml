# Issue 25, line 3b at the table's budget with the behavior models pretrained at Adam 3e-3
# instead of 1e-3 (same 5000 steps x 256; diagnostics/bdm-learning-rate.yaml measures what the
# rate does to the BDM and to diffusion BC). EDA value with the recipe (recipe/table.yaml:
# matched_tilt 0.5, ema 0.995, 1500 steps) and the critic's lean removed from its labels and
# its pick, beside best-of-n from the same BDM, plain and best-of-4, on the table's eight rows
# (remove-lean-table-{rows,rest,hopper-medium-replay}.yaml are the same at 1e-3). The
# critics are the table's. 3 seeds x 10 episodes.
include: table-base.yaml
name: locomotion-cpu-recipe-remove-lean-table-learning-rate
locomotion:
  methods: [best-of-n, eda-value]
  remove_critic_lean: true
  pretrain: {learning_rate: 0.003}
sweep:
  best_of: [1, 4]
