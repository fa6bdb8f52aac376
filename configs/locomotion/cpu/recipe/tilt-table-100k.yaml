# Issue 25, line 3b: does half the recipe's tilt (matched_tilt 0.25 against 0.5) lift EDA
# value's best-of-4 on the rows where best-of-4 after alignment falls below best-of-4 from the
# BDM (the medium-expert rows and walker2d-medium in table-100k.yaml)? Best-of-4 by the critic
# picks along the same tilt a second time, so the two compound; on hopper-medium
# (tilt-hopper-medium-critic-steps.yaml) best-of-4 rose monotonically as the tilt fell. Refuted
# if the nine-row best-of-4 average does not rise. table-100k.yaml's stages otherwise; plain and
# best-of-4. 3 seeds x 10 episodes.
include: table-100k.yaml
name: locomotion-cpu-recipe-tilt-table-100k
locomotion:
  methods: [best-of-n, eda-value]
  align: {matched_tilt: 0.25}
sweep:
  best_of: [1, 4]
