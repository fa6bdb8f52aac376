# The toy grids of the anchored 8000-step alignment (sharp-target-anchor-8000-seeds.yaml) keep
# short spikes at 8gaussians' modes and arcs at checkerboard's corners, in the behavior model's
# column as much as in the aligned one, so the "free of streaks" part of issue 25's toy line is
# not met. Are they the sampler's (DPM-Solver++ singlestep, order 3, 30 log-SNR steps), not the
# models'? The recipe's seed-0 models (configs/toy/recipe.yaml: full.yaml, ema 0.995, anchor
# 0.001, 8000 alignment steps; written out here, so the keys are the recipe's) sampled with 100
# steps instead of 30: only the samples and metrics are computed. Compare this grid with
# results/toy-recipe/toy_grid.png (seed 0's panels). Refuted if the spikes and arcs stay at 100
# steps, in either column; then they are in the learned score field.
include: ../full.yaml
name: toy-diagnostic-sampler-steps
seeds: [0]
toy:
  align: {ema: 0.995, anchor: 0.001, steps: 8000}
  sampler: {order: 3, steps: 100, spacing: log_snr}
sweep:
  align.beta: [1.0]
  align.alpha: [1.0, 3.3333333333333335]
