# A conservative critic on hopper-medium (issue 25's first line; the one row it fails with
# either critic). There the LayerNorm critic ranks the BDM's candidates near chance (Spearman
# 0.08 with their 100-step returns, critic-ranking-layer-norm.yaml), best-of-4 by it scores
# below plain sampling (27.2 against 38.0 over five draws), and EDA value falls below its BDM in
# every seed (27.9 plainly, 25.6 at best-of-4, eval-noise-layer-norm.yaml). Hypothesis: CQL's
# penalty (`critic.conservative`: Q lowered at actions uniform in the box, raised at the data's)
# makes Q prefer candidates near the data's action at each state, so the labels tilt toward the
# behavior model's own mode instead of along the critic's extrapolation. Refuted if EDA value
# stays below its BDM plainly or at best-of-4 by the same critic (means over the five sampler
# streams, 3 seeds x 10 episodes). table-layer-norm.yaml's recipe otherwise: LayerNorm critic,
# IQL 100k steps, matched tilt 0.5, ema 0.995, lean removed. Weight 1 against the TD loss
# (rewards scaled to about 1 a step) and N = 2 uniform actions per state, fixed before the run;
# N = 2 keeps the critic at about 1.8x the plain one's time.
include: ../table-layer-norm.yaml
name: locomotion-cpu-recipe-conservative-critic-hopper-medium
datasets: [hopper-medium]
locomotion:
  methods: [best-of-n, eda-value]
  critic: {conservative: {weight: 1.0, actions: 2}}
sweep:
  best_of: [1, 4]
  eval_noise: [0, 1, 2, 3, 4]
