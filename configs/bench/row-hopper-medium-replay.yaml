# Issue 26's wall-time A/B: one row's work of the locomotion table from nothing, run by two
# builds one after the other on one machine (docs/performance.md, "A row from nothing").
# base.yaml's budget written out in full, without the keys newer than c0e55e1 (the build the
# issue measured), so that build reads it too: hopper-medium-replay, two seeds (one per
# worker), the table's ten methods of that time (no IDQL, QGPO or Diffusion-QL).
name: bench-row-hopper-medium-replay
datasets: [hopper-medium-replay]
seeds: [0, 1]
locomotion:
  snapshot_root: ../../snapshots/sac
  dataset_size: 100000
  dataset_seed: 0
  alignment_fraction: 0.1
  net: {action_width: 64, state_width: 32, hidden: 128, blocks: 2, expansion: 2, dropout: 0.1}
  pretrain: {steps: 5000, batch_size: 256, learning_rate: 0.001, decay: linear}
  hidden: [256, 256]
  gmm_components: 5
  critic: {expectile: 0.7, discount: 0.99, target_rate: 0.005, learning_rate: 0.0003, batch_size: 256, steps: 20000}
  awr: {inverse_temperature: 3.0, max_weight: 100.0, steps: 10000, batch_size: 256}
  k: 16
  align: {alpha: 3.0, learning_rate: 0.0001, batch_states: 64, steps: 1500, beta: 0.2}
  sampler: {order: 2, steps: 15, spacing: time_uniform}
  episodes: 10
  best_of: 4
  methods: [gaussian-bc, gmm-bc, diffusion-bc, iql-awr, best-of-n, eda-value, eda-preference, eda-dpo, eda-plackett-luce, eda-ipo]
