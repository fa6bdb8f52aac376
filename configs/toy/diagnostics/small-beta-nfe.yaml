# Diagnostic for the full table's small-beta failures: the same trained models (seed 0,
# beta 0.1, cached in runs/toy-full) sampled with 100 instead of 30 solver steps. If the
# aligned TV to the target falls, the samples piling up on region boundaries were the ODE
# solver's discretisation, not the learned energy.
include: ../full.yaml
name: toy-small-beta-nfe100
tasks: [moons, checkerboard, 8gaussians]
seeds: [0]
toy:
  sampler: {order: 3, steps: 100, spacing: log_snr}
sweep:
  align.beta: [0.1]
