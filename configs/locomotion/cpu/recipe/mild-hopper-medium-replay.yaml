# Half the matched tilt on the hopper-medium-replay row: beta 6 = 2 x alpha x the within-state
# Q std (1.02), so alpha / beta = 0.5 nat per std, with the averaged, longer alignment of
# ema-hopper-medium-replay.yaml (ema 0.995, 6000 steps). Hypothesis: best-of-4 on top of the
# aligned policy falls below best-of-4 from the BDM because the two selections by one critic
# compound (best-of-16 from the BDM already scores below best-of-4); a milder aligned tilt then
# gives a better best-of-4 and a plain score between the BDM's and the matched tilt's.
# 3 seeds, the table's budget otherwise.
include: ../table-base.yaml
name: locomotion-cpu-recipe-mild-hopper-medium-replay
datasets: [hopper-medium-replay]
locomotion:
  methods: [best-of-n, eda-value]
  align: {ema: 0.995, steps: 6000}
dataset_overrides:
  hopper-medium-replay: {align: {beta: 6.0}}
sweep:
  best_of: [1, 4]
