# The control for hopper-medium's first-line gap (EDA value 31.3 plainly against the BDM's
# 41.2, table-layer-norm.yaml): every EDA method's pipeline with an alignment that does not move
# the weights (one step at Adam 1e-9: RMS move about 1e-8), sampled plainly. Each method's
# evaluation draws from its own noise stream, so this is the unmoved BDM under five more draws
# of the same 10 episodes per seed. If these score about 41.2, the gap is the alignment's; if
# they spread as widely, the gap is within what the draw alone moves.
include: ../table-layer-norm.yaml
name: locomotion-cpu-diagnostic-hopper-medium-unmoved-layer-norm
datasets: [hopper-medium]
locomotion:
  methods: [eda-value, eda-preference, eda-dpo, eda-plackett-luce, eda-ipo]
  best_of: 1
  align: {learning_rate: 0.000000001, steps: 1}
sweep:
  eval_noise: [0, 1, 2, 3, 4]
