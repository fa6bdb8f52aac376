# conservative-critic-margin-n1.yaml on issue 25's other two rows, fixed before either ran.
# Pre-registered, five-stream means over 3 seeds x 10 episodes: refuted if best-of-4 from the
# BDM by this critic falls more than 3 below N = 2's on either row (walker2d-medium-replay 18.5,
# halfcheetah-medium-replay 26.0; conservative-critic-margin-rest.yaml), or if EDA value at
# best-of-4 does (17.1, 26.0).
# Not run: stopped on 2026-12-25 before any of its critics finished, once
# conservative-critic-margin-n1.yaml had refuted the hypothesis on its two rows.
include: conservative-critic-margin-n1.yaml
name: locomotion-cpu-diagnostic-conservative-critic-margin-n1-rest
datasets: [walker2d-medium-replay, halfcheetah-medium-replay]
