# The margin critic with one uniform action per state instead of two (issue 25's 5-hour line).
# The critic is 70 % of table-margin.yaml's 6.3 hours on two cores, and its Q step runs both
# networks on the data's 256 rows and the 2 x 256 uniform rows: the GEMM work, at the CPU's
# peak. With N = 1 the Q step runs 512 rows, and the hinge becomes
# `max(0, Q(s, a_u) - Q(s, a) + m)` for one uniform action a_u per state and step (the
# log-mean-exp of one value is that value). Hypothesis: over 100k steps x 256 states the one
# draw per step bounds Q off the data as well as two, so the ranking the margin gave is kept.
# Everything else is conservative-critic-margin.yaml's (weight 1, margin 10, lean kept, IQL
# 100k, LayerNorm, the same BDMs, matched tilt 0.5, ema 0.995), fixed before the run.
# Pre-registered, five-stream means over 3 seeds x 10 episodes: refuted if best-of-4 from the
# BDM by this critic falls more than 3 below N = 2's on either row (hopper-medium 61.0,
# hopper-medium-replay 48.7; about one seed's spread), or if EDA value at best-of-4 does (61.4,
# 51.0). The stage's seconds against N = 2's are the cost it buys back.
include: conservative-critic-margin.yaml
name: locomotion-cpu-diagnostic-conservative-critic-margin-n1
locomotion:
  critic: {conservative: {weight: 1.0, actions: 1, margin: 10.0}}
