# sharp-target-checkerboard.yaml: with 8000 alignment steps checkerboard meets the sharper
# target's criterion on all three seeds (0.146 against 0.156 on the mean at anchor 0.001; 0.144
# at 0.0003), where 4000 steps miss it (0.164). Do the other five tasks hold it at 8000 steps,
# so that the line is met on 5 of 6? (2spirals is not expected to: target-pretrained-seeds.yaml
# asks whether a BDM of this budget reaches that target at all.) The anchored (0.001) 8000-step
# alignment for the sharper target, seeds 0-2; checkerboard comes from the cache. Refuted if
# fewer than 5 of 6 tasks are within the criterion on the 3-seed means.
include: recipe-8k.yaml
seeds: [0, 1, 2]
name: toy-diagnostic-sharp-target-anchor-8000-seeds
sweep:
  align.beta: [1.0]
  align.alpha: [3.3333333333333335]
  align.anchor: [0.001]
  align.steps: [8000]
