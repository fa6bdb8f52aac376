# target-pretrained.yaml on seeds 0-2, for the two tasks where the anchored alignment misses the
# sharper target's criterion (sharp-target-anchor-long-seeds.yaml): how close does a BDM of
# recipe.yaml's budget, pretrained on exact samples of mu exp(e / 0.3), get to that target? If
# its TV to the target is above the behavior model's TV to the data + 0.05, no alignment of a
# model of this budget can meet the criterion there. Seed 0 repeats target-pretrained's run
# (a check that it reproduces).
include: target-pretrained.yaml
seeds: [0, 1, 2]
tasks: [checkerboard, 2spirals]
name: toy-diagnostic-target-pretrained-seeds
sweep:
  align.alpha: [3.3333333333333335]
