# The conservative critic (recipe/conservative-critic-hopper-medium.yaml, weight 1, N = 2, its
# lean kept) lifts hopper-medium's best-of-4 from 37.9 plainly to 70.6, but on
# hopper-medium-replay it halves best-of-4 (19.4 against 38.8 with the LayerNorm critic) and EDA
# (conservative-critic-lean-kept-rest.yaml). Its penalty is unbounded below: Q at uniform actions
# falls thousands under Q at the data's (Q-step loss -5600 to -8500 at 100k steps), and the BDM's
# candidates inherit a heavy lower tail (within-state Q spread: mean 25-47, median 9-20).
# Hypothesis: that depth is what costs the replay row its level, while a bounded gap keeps
# hopper-medium's gain. The same critic with the hinge `margin: 10` (a state stops being pushed
# once Q at its data action is 10 above the uniform actions' log-mean-exp; rewards are scaled to
# a 1000-wide return range, so Q spans about 0-100 and 10 is a tenth of it), fixed before the run.
# Pre-registered, five-stream means over 3 seeds x 10 episodes: refuted if hopper-medium's
# best-of-4 from the BDM by this critic falls below 54.3 (over half its gain lost), or if
# hopper-medium-replay's stays below 29.1 (less than halfway back from 19.4 to 38.8). Issue 25's
# first line (EDA value at least its BDM plainly and at best-of-4) is reported per row beside it,
# and the within-state Q spread (label_comparison) measures the depth directly.
include: conservative-critic-lean-kept.yaml
name: locomotion-cpu-diagnostic-conservative-critic-margin
datasets: [hopper-medium, hopper-medium-replay]
locomotion:
  critic: {conservative: {weight: 1.0, actions: 2, margin: 10.0}}
