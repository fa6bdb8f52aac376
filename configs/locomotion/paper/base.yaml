# The locomotion pipeline at the paper's budget (METHOD.md; for a GPU: `--device vulkan`).
# 1M transitions per dataset (D4RL's size), the reference BDM (256 wide, 3 blocks x 4,
# dropout 0.1), 1M pretraining steps at batch 2048, IQL 1.5M steps, the alignment set over
# every dataset state, alignment 20k steps x 256 states with Adam 5e-5 (constant), 20 episodes.
seeds: [0, 1, 2, 3, 4]
locomotion:
  snapshot_root: ../../../snapshots/sac
  dataset_size: 1000000
  dataset_seed: 0
  alignment_fraction: 1.0
  net: {action_width: 128, state_width: 96, hidden: 256, blocks: 3, expansion: 4, dropout: 0.1}
  pretrain: {steps: 1000000, batch_size: 2048, learning_rate: 0.0003, decay: constant}
  hidden: [256, 256]
  gmm_components: 5
  critic: {expectile: 0.7, discount: 0.99, target_rate: 0.005, learning_rate: 0.0003, batch_size: 256, steps: 1500000}
  awr: {inverse_temperature: 3.0, max_weight: 100.0, steps: 1000000, batch_size: 256}
  k: 16
  align: {alpha: 3.0, learning_rate: 0.00005, decay: constant, batch_states: 256, steps: 20000}
  sampler: {order: 2, steps: 15, spacing: time_uniform}
  episodes: 20
  best_of: 4
  # Diffusion-QL's release: 2000 epochs x 1000 steps of 256 (its 5-step chain, eta 1, Adam 3e-4).
  diffusion_ql: {chain_steps: 5, eta: 1.0, steps: 2000000, batch_size: 256, learning_rate: 0.0003}
