# Issue 25, line 3b: does capping each state's tilt (align.cap_state_tilt, R3) lift EDA value?
# In table-100k.yaml's alignment sets the within-state standard deviation of Q varies widely
# across states (coefficient of variation 0.7-1.7; the widest tenth of the states holds 43-70 %
# of the labels' KL from uniform), so under one matched beta those states get labels several
# times sharper than matched_tilt 0.5, the sharpness that hurt every row but
# hopper-medium-replay (lean-tilt-table-100k.yaml). The cap shrinks each wider state's Q toward
# its mean to the set's mean spread. Refuted if the nine-row averages (plain and best-of-4) do
# not rise above the recipe's. table-100k.yaml's stages and recipe otherwise. 3 seeds x 10
# episodes.
include: table-100k.yaml
name: locomotion-cpu-recipe-cap-table-100k
locomotion:
  methods: [best-of-n, eda-value]
  align: {cap_state_tilt: true}
sweep:
  best_of: [1, 4]
