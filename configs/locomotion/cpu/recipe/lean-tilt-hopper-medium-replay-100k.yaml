# After paper-hopper-medium-replay-100k.yaml (the paper's sharp tilt scores 82.4 at best-of-4
# with the critic's lean kept, 8.3 with it removed): the robust recipe with the lean kept, at
# its own tilt (matched_tilt 0.5; 44.5 with the lean removed, table-100k.yaml) and eight times
# sharper (4 nats per standard deviation; the paper's is about 20 here). If the sharp tilt
# along the lean is what scores, 4 lands near the paper's 82 and 0.5 near the recipe's 44.
# Plain and best-of-4 by Q. 3 seeds x 10 episodes.
include: table-100k.yaml
name: locomotion-cpu-recipe-lean-tilt-hopper-medium-replay-100k
datasets: [hopper-medium-replay]
locomotion:
  methods: [eda-value]
  remove_critic_lean: false
sweep:
  align.matched_tilt: [0.5, 4.0]
  best_of: [1, 4]
