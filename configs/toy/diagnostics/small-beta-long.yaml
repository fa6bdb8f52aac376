# Diagnostic for the full table's small-beta failures: the alignment budget. The same
# behavior models (seed 0, cached in runs/toy-full) aligned at beta 0.1 for 4000 instead of
# 1000 steps. If the aligned TV to the target falls toward the floor, the full budget was
# too short for a tilt of alpha / beta = 10.
include: ../full.yaml
name: toy-small-beta-long
tasks: [moons, checkerboard, 8gaussians]
seeds: [0]
toy:
  align: {steps: 4000}
sweep:
  align.beta: [0.1]
