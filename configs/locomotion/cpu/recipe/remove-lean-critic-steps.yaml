# Issue 25: the critic's shared lean removed (remove_critic_lean) on top of the 100k-step
# critic. IQL 100k already lifts EDA value above its BDM plainly on hopper-medium, walker2d-
# and halfcheetah-medium-replay (critic-steps-hopper-medium.yaml, critic-steps-rows.yaml), but
# its best-of-4 stays below the BDM's on two of them; on hopper-medium the longer critic keeps
# part of its lean (foot t = 4.5-5.6). Does removing what is left close the best-of-4 gap?
# 25k-step BDM, the recipe, the one-step ranking of the lean-free Q on 256 dataset states.
# 3 seeds x 10 episodes.
include: critic-steps-rows.yaml
name: locomotion-cpu-recipe-remove-lean-critic-steps
datasets: [hopper-medium, walker2d-medium-replay, halfcheetah-medium-replay]
locomotion:
  remove_critic_lean: true
