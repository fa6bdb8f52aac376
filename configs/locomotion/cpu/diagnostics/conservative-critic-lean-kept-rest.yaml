# conservative-critic-lean-kept.yaml (hopper-medium) and its walker2d-medium-replay twin found
# that the conservative critic with its lean kept puts EDA value above its BDM at best-of-4 on
# both rows where the LayerNorm critic failed issue 25's first line (hopper-medium 73.9 against
# 70.6; walker2d-medium-replay 14.7 against 13.3), though hopper-medium's plain cell still falls
# 1.9 short. Does the critic keep the two rows where the LayerNorm critic already passed
# (eval-noise-layer-norm.yaml, five-stream means: hopper-medium-replay EDA 16.4 / 49.7 against
# 13.0 / 38.8; halfcheetah-medium-replay 9.8 / 28.5 against 7.6 / 28.0, plainly / best-of-4)?
# Pre-registered, per row: refuted if EDA value is below its BDM plainly or at best-of-4 by the
# same critic (five-stream means, 3 seeds x 10 episodes); also compared with those LayerNorm
# cells. If it holds on both, the conservative critic runs on the other five rows.
include: conservative-critic-lean-kept.yaml
name: locomotion-cpu-diagnostic-conservative-critic-lean-kept-rest
datasets: [hopper-medium-replay, halfcheetah-medium-replay]
