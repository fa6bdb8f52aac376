# The reference SAC (configs/sac/reference.yaml) on the CPU budget: 300k environment steps
# instead of 1M (measured 2026-12-16: 34 steps/s each with two runs on the two cores, so about
# 2.5 h per environment). A run folder trained with this
# file continues to the full budget with `--config configs/sac/reference.yaml`.
hidden: [256, 256]
learning_rate: 0.0003
batch_size: 256
discount: 0.99
target_rate: 0.005
warmup_steps: 5000
total_steps: 300000
initial_temperature: 1.0
eval_every: 10000
eval_episodes: 10
checkpoint_every: 20000
