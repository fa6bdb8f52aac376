# SAC as the D4RL recipes need it: 256-256 networks, Adam 3e-4, batch 256, gamma 0.99,
# tau 0.005, 5000 uniform-random warm-up steps, target entropy -|A|, 1M environment steps,
# a policy snapshot evaluated over 10 episodes every 10k steps, a resumable state every 20k.
hidden: [256, 256]
learning_rate: 0.0003
batch_size: 256
discount: 0.99
target_rate: 0.005
warmup_steps: 5000
total_steps: 1000000
initial_temperature: 1.0
eval_every: 10000
eval_episodes: 10
checkpoint_every: 20000
