# Issue 25's toy line for the sharper target mu exp(e / 0.3), in recipe.yaml's (alpha 1/0.3,
# beta 1) form with the weight average: fitted directly, a BDM of this budget reaches the
# target on five of six tasks (target-pretrained.yaml), so the alignment falls short. Is it
# short of steps? The recipe's 1000 alignment steps (reproducing toy-recipe) against 4000.
# Seed 0, as toy-recipe.
include: recipe-8k.yaml
seeds: [0]
name: toy-diagnostic-sharp-target-long
toy:
  align: {anchor: 0.0}  # recipe.yaml before the anchor
sweep:
  align.beta: [1.0]
  align.alpha: [3.3333333333333335]
  align.steps: [1000, 4000]
