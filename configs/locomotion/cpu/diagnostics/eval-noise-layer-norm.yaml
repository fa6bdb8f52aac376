# How far does a score move with the sampler's draw alone? Every method's evaluation draws its
# samples from its own noise stream, so the BDM's plain score and EDA's are two draws as well as
# two models. On hopper-medium the unmoved BDM scores 29.6 to 43.1 (3-seed means) plainly under
# six such streams, which is the size of the first line's gap there (EDA 31.3 against 41.2).
# Here best-of-n's BDM and table-layer-norm.yaml's EDA value are each evaluated under the
# reported stream and four others (`eval_noise`), plainly and at best-of-4, on the four rows of
# issue 25's first line: the same models and the same 10 episodes per seed, 5 draws of each.
# The reported table stays stream 0; this measures its resolution.
include: ../table-layer-norm.yaml
name: locomotion-cpu-diagnostic-eval-noise-layer-norm
datasets: [hopper-medium, hopper-medium-replay, walker2d-medium-replay, halfcheetah-medium-replay]
locomotion:
  methods: [best-of-n, eda-value]
sweep:
  eval_noise: [0, 1, 2, 3, 4]
  best_of: [1, 4]
