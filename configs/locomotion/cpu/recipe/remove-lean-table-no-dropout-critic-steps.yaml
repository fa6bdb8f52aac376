# Issue 25, line 3a with no extra pretraining time: the BDMs of remove-lean-table-no-dropout.yaml
# (5000 steps x 256 at Adam 3e-3, no dropout) with IQL trained 100k steps instead of 20k, the
# recipe and the critic's lean removed. On the 25k-step BDMs this critic with the lean removed
# met line 3a on 6 of 8 comparisons (remove-lean-critic-steps.yaml); with the table's critic the
# no-dropout BDMs meet it on 4 of 8, and hopper-medium falls from 42.8 to 23.9 under the 20k
# critic's tilt. The four rows of line 3a and the two medium-expert rows, whose 100k critics
# critic-steps-expert.yaml already trained. 3 seeds x 10 episodes.
include: remove-lean-table-no-dropout.yaml
name: locomotion-cpu-recipe-remove-lean-table-no-dropout-critic-steps
datasets: [hopper-medium-replay, hopper-medium, walker2d-medium-replay, halfcheetah-medium-replay, hopper-medium-expert, walker2d-medium-expert]
locomotion:
  critic: {steps: 100000}
