# Issue 25, line 3a's one failing row: on hopper-medium the 3e-3/no-dropout BDM scores 42.8
# plainly and EDA value with IQL 100k 30.0 (remove-lean-table-no-dropout-critic-steps.yaml,
# matched_tilt 0.5). With the 20k critic, EDA fell as the tilt grew (rows.yaml). If the 100k
# critic still points the wrong way here, EDA falls monotonically with the tilt again (0.25 above
# 0.5 above 1); if the tilt is only too sharp, 0.25 keeps the BDM's level. 3 seeds x 10 episodes.
include: remove-lean-table-no-dropout-critic-steps.yaml
name: locomotion-cpu-recipe-tilt-hopper-medium-critic-steps
datasets: [hopper-medium]
sweep:
  align.matched_tilt: [0.25, 1.0]
