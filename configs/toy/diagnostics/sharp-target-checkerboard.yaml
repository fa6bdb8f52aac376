# sharp-target-anchor-long-seeds.yaml: the anchored 4000-step alignment meets the sharper-target
# toy criterion on 4 of 6 tasks over three seeds; checkerboard misses by 0.008 on the mean (0.164
# against 0.156) and 2spirals by 0.057. Fitted on the sharper target directly, a BDM of this
# budget reaches checkerboard's target at 0.096 but 2spirals' only at 0.189, above its criterion
# (target-pretrained.yaml, seed 0; three seeds: target-pretrained-seeds.yaml). So the fifth task
# can only be checkerboard. Does more alignment (8000 steps) or a smaller anchor (0.0003) bring
# its 3-seed mean under the criterion? Anchor 0.001 at 4000 steps is the long-seeds run, from
# the cache. Refuted if no arm's 3-seed mean is at or under the criterion.
include: recipe-8k.yaml
seeds: [0, 1, 2]
tasks: [checkerboard]
name: toy-diagnostic-sharp-target-checkerboard
sweep:
  align.beta: [1.0]
  align.alpha: [3.3333333333333335]
  align.anchor: [0.0003, 0.001]
  align.steps: [4000, 8000]
