# recipe-behavior-32k-checkerboard.yaml: from the 32,000-step BDMs, 16,000 anchored alignment
# steps bring checkerboard's sharper target within the criterion on every seed (0.103 against
# 0.112), where 8000 missed (0.118). Does the longer alignment keep the other five tasks within
# theirs, so that the sharper target holds on 6 of 6? All six tasks, the sharper target only,
# 16,000 steps, the same BDMs (checkerboard's runs come from the cache). Seed 0 first
# (`--seed 0`): refuted if fewer than 6 of 6 tasks are within that seed's criterion (the BDM's
# TV to the data + 0.05). A pass is a reason to run seeds 1 and 2, not a new recipe.
include: recipe-behavior-32k.yaml
name: toy-diagnostic-recipe-behavior-32k-sharp-16k
toy:
  align: {steps: 16000}
sweep:
  align.beta: [1.0]
  align.alpha: [3.3333333333333335]
