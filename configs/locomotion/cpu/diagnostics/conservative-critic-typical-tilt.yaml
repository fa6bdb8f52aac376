# conservative-critic-lean-kept.yaml leaves hopper-medium's plain cell short: EDA value 36.0
# against its BDM's 37.9 (five-stream means), while best-of-4 by the same critic scores 70.6,
# and the aligned weights move a third as far as with the LayerNorm critic. The matched tilt
# sets beta from the mean over states of Q's within-state standard deviation, and with this
# critic that mean is 2.4-2.8x the median state's (seeds 0/1/2: mean 47.3/24.6/41.8, median
# 19.5/8.8/17.8, 90th percentile 55.4/23.0/52.9; examples/label_comparison.rs on the cached
# sets): a few states with huge spreads set beta, so the typical state tilts by about 0.2 nats
# per standard deviation instead of 0.5. Hypothesis: EDA plain falls short because it is
# under-tilted. matched_tilt 1.25 (the median state at about 0.5) with cap_state_tilt (no state
# above 1.25 nats per its own std), the same BDMs, critics and sets. Pre-registered: refuted if
# EDA value's plain five-stream mean is not above its BDM's 37.9 (3 seeds x 10 episodes);
# best-of-4 also compared with 70.6 / 73.9.
include: conservative-critic-lean-kept.yaml
name: locomotion-cpu-diagnostic-conservative-critic-typical-tilt
locomotion:
  align: {matched_tilt: 1.25, cap_state_tilt: true}
