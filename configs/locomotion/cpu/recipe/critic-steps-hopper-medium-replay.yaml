# Issue 25: recipe/critic-steps-rows.yaml's question on the fourth row of the first acceptance
# line. recipe/bdm-steps.yaml's hopper-medium-replay runs (25k-step BDM, the recipe:
# matched_tilt 0.5, ema 0.995) with IQL trained 100k steps instead of 20k, and the critic's
# one-step ranking and lean on 256 dataset states. With the 20k critic this row already has
# EDA above its BDM both ways (18.3 / 27.5 against 13.3 / 25.2); the question is whether the
# longer critic, which the other rows may need, keeps it there. 3 seeds x 10 episodes.
include: bdm-steps.yaml
name: locomotion-cpu-recipe-critic-steps-hopper-medium-replay
locomotion:
  methods: [best-of-n, eda-value]
  critic: {steps: 100000}
  critic_ranking: {states: 256, horizon: 1}
