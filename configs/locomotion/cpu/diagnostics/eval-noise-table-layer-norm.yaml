# eval-noise-layer-norm.yaml on all nine rows at best-of-4, for the table line (EDA value's
# nine-row average against best-of-4's): best-of-n's BDM and table-layer-norm.yaml's EDA value
# under the reported sampler-noise stream and four others, the same models and episodes. The
# first line's four rows come from eval-noise-layer-norm.yaml's cache.
include: ../table-layer-norm.yaml
name: locomotion-cpu-diagnostic-eval-noise-table-layer-norm
locomotion:
  methods: [best-of-n, eda-value]
sweep:
  eval_noise: [0, 1, 2, 3, 4]
