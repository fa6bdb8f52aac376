# Issue 25: does the longer-trained critic carry to the other rows? On hopper-medium, IQL
# trained 100k steps instead of 20k turned EDA value with the recipe from 22.6 to 56.2 plainly,
# above its BDM's 51.4 (critic-steps-hopper-medium.yaml), and turned the critic's shared lean
# partly to the helpful side. Here recipe/bdm-steps-rows.yaml's walker2d-medium-replay and
# halfcheetah-medium-replay runs (25k-step BDM, the recipe) with critic.steps 100000, and the
# critic's one-step ranking and lean on 256 dataset states. 3 seeds x 10 episodes.
include: bdm-steps-rows.yaml
name: locomotion-cpu-recipe-critic-steps-rows
datasets: [walker2d-medium-replay, halfcheetah-medium-replay]
locomotion:
  critic: {steps: 100000}
  critic_ranking: {states: 256, horizon: 1}
