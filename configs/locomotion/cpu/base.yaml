# The locomotion pipeline on the CPU budget (issue 7). Every file in this folder includes this
# one and sets its dataset and EDA's beta (METHOD.md, Appendix E). A run (dataset x seed) takes
# about 10-15 minutes on one core; `eda run` runs two at a time on two cores.
#
# Per stage: 100k generated transitions; BDM and diffusion BC (trunk 128 wide, 2 blocks, a
# quarter of the reference width), Gaussian and GMM BC: 5000 steps x 256; IQL (256-256):
# 20k steps x 256; AWR: 10k steps; alignment set: K = 16 candidates for 10 % of the states;
# alignment: 1500 steps x 64 states, Adam 1e-4, alpha 3; evaluation: 10 episodes, best-of-4
# by Q; sampler: DPM-Solver order 2, 15 steps, clipped to the action box. Diffusion-QL: its
# 5-step chain, eta 1, 5000 steps x 256 (the behavior models' budget) on the IQL critic.
seeds: [0, 1, 2]
locomotion:
  snapshot_root: ../../../snapshots/sac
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
  align: {alpha: 3.0, learning_rate: 0.0001, batch_states: 64, steps: 1500}
  sampler: {order: 2, steps: 15, spacing: time_uniform}
  episodes: 10
  best_of: 4
  diffusion_ql: {chain_steps: 5, eta: 1.0, steps: 5000, batch_size: 256, learning_rate: 0.0003}
