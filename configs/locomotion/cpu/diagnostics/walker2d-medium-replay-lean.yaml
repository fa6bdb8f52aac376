# hopper-medium-lean.yaml's test on a second row. On walker2d-medium-replay (25k-step BDM,
# the table's critic) Q's pick leans toward larger values of action coordinate 4 (the left
# leg) in all three seeds, +0.39 to +0.53 candidate standard deviations, t = 6.7-11.5 over 256
# states (critic-ranking-myopic.yaml); best-of-4 by Q scores 9.9 against the BDM's 10.8
# plainly. Does the lean alone give best-of-4's score, and the opposite lean the opposite? Here
# best-of-4 picks by coordinate 4 alone, largest and smallest. 3 seeds x 10 episodes.
include: ../recipe/bdm-steps-rows.yaml
name: locomotion-cpu-diagnostic-walker2d-medium-replay-lean
datasets: [walker2d-medium-replay]
locomotion:
  methods: [best-of-n]
sweep:
  best_of: [4]
  best_of_lean.dimension: [4]
  best_of_lean.sign: [1, -1]
