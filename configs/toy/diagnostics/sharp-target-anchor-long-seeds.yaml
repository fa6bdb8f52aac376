# sharp-target-anchor-long.yaml, seed 0: anchor 0.001 with 4000 alignment steps meets issue
# 25's toy criterion for the sharper target mu exp(e / 0.3) on 4 of 6 tasks. Does it on seeds
# 1 and 2? The anchored 4000-step arm alone (seed 0's run from the cache); its 1000-step arm
# over three seeds is sharp-target-anchor-seeds.yaml's. Refuted if the 3-seed means do not
# stay at 4 of 6 or more.
include: recipe-8k.yaml
seeds: [0, 1, 2]
name: toy-diagnostic-sharp-target-anchor-long-seeds
sweep:
  align.beta: [1.0]
  align.alpha: [3.3333333333333335]
  align.anchor: [0.001]
  align.steps: [4000]
