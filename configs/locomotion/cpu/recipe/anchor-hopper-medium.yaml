# The anchor (R1, `align.anchor`) on hopper-medium with table-layer-norm.yaml's recipe: the one
# row of issue 25's first line that fails (EDA value 26.4 at best-of-4 against best-of-4's
# 28.6 from its BDM; plainly 31.3 against 41.2). There even labels permuted among each state's
# candidates take EDA below its BDM in two seeds of three (shuffled-labels-table.yaml), so the
# loss is the alignment's drift, not only the critic's ranking. Hypothesis: holding pi's
# prediction of the clean action to mu's (anchor 1) brings EDA back to at least its BDM, plainly
# and at best-of-4. Refuted if it stays below on both means. 3 seeds x 10 episodes.
include: ../table-layer-norm.yaml
name: locomotion-cpu-recipe-anchor-hopper-medium
datasets: [hopper-medium]
locomotion:
  methods: [best-of-n, eda-value]
sweep:
  align.anchor: [0.0, 1.0]
  best_of: [1, 4]
  eval_noise: [0, 1, 2, 3, 4]
