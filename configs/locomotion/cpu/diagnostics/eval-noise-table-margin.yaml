# eval-noise-table-layer-norm.yaml for table-margin.yaml: best-of-n's BDM and the margin table's
# EDA value at best-of-4 under the reported sampler-noise stream and four others, the same models
# and episodes, all nine rows. It asks whether the table line (EDA value's nine-row average at
# least best-of-4's; 38.9 against 37.1 on the reported stream) holds on the five-stream mean,
# and in how many streams. Written before it ran; nothing is trained (every model is in the
# table's cache).
include: ../table-margin.yaml
name: locomotion-cpu-diagnostic-eval-noise-table-margin
locomotion:
  methods: [best-of-n, eda-value]
sweep:
  eval_noise: [0, 1, 2, 3, 4]
