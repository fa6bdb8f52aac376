# The robust recipe (docs/robust-alignment.md) on the other rows issue 25 names: the matched
# tilt (beta = alpha x the alignment set's within-state Q std / matched_tilt, computed from the
# set) at 1 and 0.5 nats per std, an average of the aligned weights (ema 0.995) and 6000
# alignment steps instead of 1500, chosen on hopper-medium-replay (ema- and
# mild-hopper-medium-replay.yaml). Against best-of-n from the same BDM;
# the paper recipe's EDA on these rows is the table's (results/locomotion). 3 seeds, the
# table's budget otherwise.
include: ../table-base.yaml
name: locomotion-cpu-recipe-rows
datasets: [hopper-medium, walker2d-medium-replay, halfcheetah-medium-replay]
locomotion:
  methods: [best-of-n, eda-value]
  align: {ema: 0.995, steps: 6000}
sweep:
  align.matched_tilt: [1.0, 0.5]
  best_of: [1, 4]
