# sampler-steps.yaml: the spikes at 8gaussians' modes and the arcs at checkerboard's corners stay
# with 100 solver steps, in the behavior model's column as in the aligned ones, so they are in
# the learned score field, and the alignment inherits them. Are they the BDM's underfitting at
# the full toy budget (8000 pretraining steps)? The behavior models of 8gaussians and
# checkerboard, seed 0, pretrained 8000 (the recipe's, cached) and 32,000 steps. Only the
# behavior column matters here: the alignment is cut to 10 steps to keep the run short, so the
# aligned column is the behavior model again. Refuted if at 32,000 steps the spikes and arcs
# are as visible and the behavior model's TV to the data does not fall.
include: ../full.yaml
name: toy-diagnostic-behavior-steps
tasks: [8gaussians, checkerboard]
seeds: [0]
toy:
  align: {ema: 0.995, anchor: 0.001, steps: 10}
sweep:
  align.beta: [1.0]
  pretrain.steps: [8000, 32000]
