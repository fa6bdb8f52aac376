# Issue 25, acceptance line 3b at the table's budget: the recipe (table.yaml: matched_tilt 0.5,
# ema 0.995, 1500 steps) with the critic's shared lean removed from best-of-n's and EDA's pick
# and from EDA's labels (remove_critic_lean), on four rows of the table. Diffusion BC is not
# rerun: its stages are the table's, deterministic from the config, so recipe/table.yaml's
# column is its score here.
# On hopper-medium-replay the same setting gives EDA value 30.0 at best-of-4 against the recipe
# table's 16.7 (remove-lean-table-hopper-medium-replay.yaml). Question: does EDA value's average
# over the table reach diffusion BC's and best-of-n's without a larger budget? The other rows:
# remove-lean-table-rows.yaml (halfcheetah-medium-expert is not in recipe/table.yaml
# either). Every stage is the table's, 3 seeds x 10 episodes.
include: table-base.yaml
name: locomotion-cpu-recipe-remove-lean-table-rest
datasets: [hopper-medium-expert, walker2d-medium, walker2d-medium-expert]
locomotion:
  methods: [best-of-n, eda-value]
  remove_critic_lean: true
sweep:
  best_of: [1, 4]
