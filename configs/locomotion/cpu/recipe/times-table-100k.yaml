# Issue 25, line 3b: does aligning only at diffusion times up to 0.6 lift EDA value? In
# table-100k.yaml's score moves (score_move.csv), pi's field moves with cosine 0.3-0.5 to the
# tilt's own score at t < 0.6, but at t in (0.6, 1] it moves 0.5-5.7 times the target's size
# with cosine 0.08-0.26: where samples are nearly pure noise, the alignment mostly adds noise to
# the field that sampling starts from. Refuted if the move above t = 0.6 does not shrink, or if
# the nine-row averages (plain and best-of-4) do not rise above the recipe's.
# table-100k.yaml's stages and recipe otherwise. 3 seeds x 10 episodes.
include: table-100k.yaml
name: locomotion-cpu-recipe-times-table-100k
locomotion:
  methods: [best-of-n, eda-value]
  align: {max_time: 0.6}
sweep:
  best_of: [1, 4]
