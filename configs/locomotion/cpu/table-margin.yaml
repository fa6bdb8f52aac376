# table-layer-norm.yaml with the bounded conservative critic (issue 25): IQL with LayerNorm and
# CQL's penalty as a per-state hinge (`critic.conservative`: weight 1, N = 2 uniform actions per
# state, margin 10), its lean kept (`remove_critic_lean: false`), for every method that reads
# the critic; everything else table-layer-norm.yaml's (the same data, behavior models, seeds,
# evaluation, matched tilt 0.5 and ema 0.995 for EDA). It is the critic recipe of
# diagnostics/conservative-critic-margin*.yaml, chosen there on issue 25's four rows (best-of-4
# from the BDM averaging 38.6 over five sampler streams against 27.4 with the LayerNorm critic),
# fixed before this table ran and not tuned per row. Report: results/locomotion-margin/.
#
# Pre-registered (3 seeds x 10 episodes, the table's one sampler stream): refuted if EDA
# value's average falls below the larger of diffusion BC's and best-of-n's averages (issue 25's
# table line), reported beside table-layer-norm.yaml's (EDA value 31.3, best-of-n 30.0,
# diffusion BC 26.2).
#
# Measured on two cores (`--workers 2`): a row from nothing about 42 min (critics 1200-1273 s
# each, two at once), a row with its critics cached about 10 min; so from the diagnostics'
# cache (the four rows' twelve critics) about 3.5 h, from nothing about 6.3 h. Run it a few rows
# at a time with `--datasets`; the finished runs are committed under results/locomotion-margin/runs/.
include: table-layer-norm.yaml
name: locomotion-margin
locomotion:
  remove_critic_lean: false
  critic: {conservative: {weight: 1.0, actions: 2, margin: 10.0}}
