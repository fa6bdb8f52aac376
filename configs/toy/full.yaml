# The full toy table: all six tasks, three betas, three seeds, a wider net trained four times
# longer than the quickstart and a finer sampler. About 40 minutes per seed on two cores.
include: base.yaml
name: toy-full
seeds: [0, 1, 2]
toy:
  net: {action_dim: 2, state_dim: 0, action_width: 96, hidden: 128, blocks: 2, expansion: 2, dropout: 0.0}
  pretrain: {steps: 8000, batch_size: 512, learning_rate: 0.003, decay: linear}
  align: {steps: 1000}
  sampler: {order: 3, steps: 30, spacing: log_snr}
sweep:
  align.beta: [0.1, 0.3, 1.0]
