# Issue 25: the fourth row of remove-lean-critic-steps.yaml. The best configuration found so far
# for the first acceptance line (25k-step BDM, IQL 100k, the recipe, the critic's shared lean
# removed) was measured on hopper-medium, walker2d- and halfcheetah-medium-replay only; here it
# runs on hopper-medium-replay, where IQL 100k with Q's labels gives EDA value 17.6 / 39.7
# against the BDM's 13.3 / 38.9 (critic-steps-hopper-medium-replay.yaml) and IQL 20k with the
# lean removed 20.8 / 50.3 (remove-lean-rows.yaml). Does the lean-free pick still help on top
# of the longer critic, and does EDA keep up with it? 3 seeds x 10 episodes.
include: critic-steps-hopper-medium-replay.yaml
name: locomotion-cpu-recipe-remove-lean-critic-steps-hopper-medium-replay
locomotion:
  remove_critic_lean: true
