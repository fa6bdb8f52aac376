# Shared settings of the toy experiments (TOY.md). Every field is an
# eda_align::toy_pipeline::ToyConfig field; files that include this one override keys.
toy:
  dataset_size: 1000000
  net:
    action_dim: 2
    state_dim: 0
    action_width: 64        # + 32 time features = hidden
    hidden: 96
    blocks: 2
    expansion: 2
    dropout: 0.0
  pretrain:
    steps: 1600
    batch_size: 512
    learning_rate: 0.003
    decay: linear
  alignment_groups: 100000
  k: 16
  align:
    loss: value
    alpha: 1.0
    beta: 0.3
    learning_rate: 0.0003
    decay: linear
    batch_states: 64
    steps: 400
  sampler:
    order: 3
    steps: 15
    spacing: log_snr
  eval_samples: 100000
  reference_size: 1000000
report:
  toy_grid: true
