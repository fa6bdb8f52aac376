# Why the paper's recipe scores 82.4 on hopper-medium-replay at table-100k.yaml's budget
# (paper-table-100k.yaml), where the robust recipe scores 44.5: the paper's recipe differs in
# three ways: its beta (0.2, a far sharper tilt than matched_tilt 0.5), no weight average, and
# the critic's Q with its shared lean. This crosses the last two (remove_critic_lean x ema), so
# what is left is the tilt. Plain and best-of-4. 3 seeds x 10 episodes.
include: paper-table-100k.yaml
name: locomotion-cpu-recipe-paper-hopper-medium-replay-100k
datasets: [hopper-medium-replay]
sweep:
  remove_critic_lean: [false, true]
  align.ema: [0.0, 0.995]
  best_of: [1, 4]
