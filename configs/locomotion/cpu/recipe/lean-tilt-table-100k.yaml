# Line 3b after lean-tilt-hopper-medium-replay-100k.yaml: on hopper-medium-replay, with the
# critic's lean kept, EDA's best-of-4 rises with the tilt (36.2 at matched tilt 0.5, 52.1 at 4,
# 82.4 at the paper's, about 20). Does a sharper tilt with the lean kept beat the recipe (tilt
# 0.5, lean removed: 25.4 at best-of-4) across the nine rows, or is hopper-medium-replay the
# exception (the paper's tilt averages 23.7)? table-100k.yaml's stages, the lean kept in labels
# and pick, matched tilt 1 and 4, ema 0.995. Plain and best-of-4. 3 seeds x 10 episodes.
include: table-100k.yaml
name: locomotion-cpu-recipe-lean-tilt-table-100k
locomotion:
  methods: [best-of-n, eda-value]
  remove_critic_lean: false
sweep:
  align.matched_tilt: [1.0, 4.0]
  best_of: [1, 4]
