# Label sharpness on the hopper-medium-replay row: the table's tilt alpha / beta = 15 (beta 0.2)
# is far sharper than best-of-4's. Within a state the critic's Q has a standard deviation of
# about 1 among the 16 candidates (`eda data inspect` on the alignment set), and best-of-4 is
# about an exponential tilt exp(Q / std), i.e. alpha / beta = 1. EDA value at beta 1 and 3
# (alpha / beta = 3 and 1), without and with the anchor (R1); 3 seeds, the table's budget.
include: ../table-base.yaml
name: locomotion-cpu-recipe-sharpness-hopper-medium-replay
datasets: [hopper-medium-replay]
locomotion:
  methods: [best-of-n, eda-value]
sweep:
  align.beta: [1.0, 3.0]
  align.anchor: [0.0, 1.0]
  best_of: [1, 4]
