# Issue 25's first look, one seed (exploration, not a result): the paper's recipe (the table's
# alignment) against the anchor (R1, docs/robust-alignment.md) at four weights, after 15 and
# 1500 steps, on the hopper-medium-replay row. Each EDA record carries its score field's move
# per diffusion-time bin next to the tilt's own (score_move.csv) and the share of unclipped
# samples outside the action box (summary.csv's outside_box).
include: ../table-base.yaml
name: locomotion-cpu-recipe-hopper-medium-replay-score-move
seeds: [0]
datasets: [hopper-medium-replay]
locomotion:
  methods: [best-of-n, eda-value]
sweep:
  align.steps: [15, 1500]
  align.anchor: [0.0, 0.1, 1.0, 10.0]
  best_of: [1, 4]
