# Issue 25, after diagnostics/bdm-learning-rate.yaml: is the 5000-step BDM held back by the
# trunk's dropout (0.1 at every block's input, pretraining only)? At 5000 steps the models
# underfit (their denoising loss still falls at the last step), where dropout costs fit
# without buying generalisation. If so, dropout 0 lowers the BDM's final loss and lifts its
# plain samples; it is refuted if neither moves. Dropout is shared with diffusion BC, which
# gets the same setting. Behavior models at Adam 3e-3 (the learning-rate diagnostic's better
# rate), plain samples, the table's critics. 3 seeds x 10 episodes.
include: ../recipe/table.yaml
name: locomotion-cpu-diagnostic-bdm-dropout
locomotion:
  methods: [diffusion-bc, best-of-n]
  best_of: 1
  pretrain: {learning_rate: 0.003}
sweep:
  net.dropout: [0.1, 0.0]
ablation: net.dropout
