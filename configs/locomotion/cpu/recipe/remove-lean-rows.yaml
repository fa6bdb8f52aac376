# Issue 25: the recipe with the critic's shared lean removed. Best-of-4 by Q minus the lean
# that Q shares across states (fitted offline on the alignment set, critic_lean.rs) scores
# above best-of-4 by Q on hopper-medium (38.3 against 24.2) and halfcheetah-medium-replay
# (14.8 against 11.8), the same on walker2d-medium-replay (9.9), and 30.4 against 16.9 on
# hopper-medium-replay at the table's budget (diagnostics/remove-lean{,-table}.yaml). Here the
# same Q, without its lean, is also EDA's label (remove_critic_lean), on the four rows of
# issue 25's first acceptance line with recipe/bdm-steps{,-rows}.yaml's budget (25k-step BDM,
# the table's 20k critic, matched_tilt 0.5, ema 0.995, 1500 steps). Question: does EDA value
# then beat its BDM plainly and at best-of-4 on every row?
# 3 seeds x 10 episodes.
include: bdm-steps-rows.yaml
name: locomotion-cpu-recipe-remove-lean-rows
datasets: [hopper-medium-replay, hopper-medium, walker2d-medium-replay, halfcheetah-medium-replay]
locomotion:
  remove_critic_lean: true
