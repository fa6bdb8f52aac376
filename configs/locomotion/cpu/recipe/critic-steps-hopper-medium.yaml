# Issue 25: on hopper-medium the table's critic (20k IQL steps) does not rank the 25k-step
# BDM's candidates (Spearman's correlation of Q with simulator returns 0.07 over 3 seeds,
# diagnostics/critic-ranking.yaml), best-of-4 halves the BDM's score and the recipe falls with
# it. Question: does a critic trained five times longer (100k steps, minutes per run) rank them,
# and does the recipe then keep or beat the BDM? recipe/bdm-steps-rows.yaml's hopper-medium
# runs with critic.steps 100000 and the ranking diagnostic on. 3 seeds x 10 episodes.
include: bdm-steps-rows.yaml
name: locomotion-cpu-recipe-critic-steps-hopper-medium
datasets: [hopper-medium]
locomotion:
  critic: {steps: 100000}
  critic_ranking: {states: 32, horizon: 100}
