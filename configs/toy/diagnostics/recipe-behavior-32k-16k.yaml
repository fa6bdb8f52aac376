# recipe-behavior-32k-sharp-16k.yaml: from the 32,000-step BDMs, 16,000 anchored alignment
# steps bring the sharper target within the criterion on 6 of 6 tasks and on every seed (where
# 8000 steps missed checkerboard). Would the same length keep beta = 1 within as well, so that
# the toy recipe could become 32,000 pretraining steps + 16,000 alignment steps for both
# targets? beta = 1 (the data's own energies as the target), all six tasks, 16,000 steps, the
# same BDMs (from the cache). Refuted if fewer than 5 of 6 tasks are within the criterion (the
# BDM's TV to the data + 0.05) on the 3-seed means; also reported: whether any task's TV rises
# against 8000 steps (recipe-behavior-32k.yaml). Seed 0 first (`--seed 0`), its records
# committed, then `--seed 1 --seed 2`.
include: recipe-behavior-32k.yaml
name: toy-diagnostic-recipe-behavior-32k-16k
toy:
  align: {steps: 16000}
sweep:
  align.beta: [1.0]
  align.alpha: [1.0]
