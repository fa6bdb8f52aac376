# Issue 25, line 3b: the same two medium-expert rows with IQL trained 100k steps instead of 20k
# (the BDM and everything else at the table's budget, the lean removed). If the 20k critic's
# poor ranking (diagnostics/critic-ranking-expert.yaml) is undertraining, the longer critic
# ranks the candidates (Spearman up, the pick above the mean return) and best-of-4 is no longer
# below plain sampling. Best-of-n and EDA value, best-of-1 and 4, the ranking diagnostic as
# there, 3 seeds x 10 episodes.
include: ../diagnostics/critic-ranking-expert.yaml
name: locomotion-cpu-recipe-critic-steps-expert
locomotion:
  methods: [best-of-n, eda-value]
  critic: {steps: 100000}
sweep:
  best_of: [1, 4]
