# recipe/bdm-steps.yaml on the other three rows of issue 25's first acceptance line:
# hopper-medium, walker2d-medium-replay and halfcheetah-medium-replay. Every BDM 25,000
# pretraining steps instead of the table's 5000, the table's critic (20k IQL steps), the recipe
# (matched_tilt 0.5, ema 0.995) at the table's 1500 alignment steps. Question: does the recipe
# beat its BDM, plainly and at best-of-4, on every row once the BDM is trained as long as
# diffusion BC needs (it does on hopper-medium-replay)? Diffusion BC is left out to fit the
# session (hopper-medium's at 25k steps: diagnostics/hopper-medium-bdm-steps.yaml).
# 3 seeds x 10 episodes.
include: bdm-steps.yaml
name: locomotion-cpu-recipe-bdm-steps-rows
datasets: [hopper-medium, walker2d-medium-replay, halfcheetah-medium-replay]
locomotion:
  methods: [best-of-n, eda-value]
