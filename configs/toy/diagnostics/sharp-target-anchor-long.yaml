# sharp-target-anchor-seeds.yaml: anchor 0.001 meets issue 25's toy criterion for the sharper
# target mu exp(e / 0.3) on 3 of 6 tasks at 1000 alignment steps, and cuts the large-time move
# to 0.6-0.8x the tilt's; sharp-target-long.yaml found that 4000 steps lower the TV without the
# anchor (2 of 6). Do the two add up? Anchor 0 and 0.001 at 1000 and 4000 steps, seed 0,
# recipe.yaml's target (alpha 1/0.3, beta 1) and weight average. Refuted if 4000 anchored steps
# do not lower the TV below both 1000 anchored steps and 4000 unanchored ones.
include: recipe-8k.yaml
seeds: [0]
name: toy-diagnostic-sharp-target-anchor-long
sweep:
  align.beta: [1.0]
  align.alpha: [3.3333333333333335]
  align.anchor: [0.0, 0.001]
  align.steps: [1000, 4000]
