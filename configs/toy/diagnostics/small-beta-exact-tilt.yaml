# Diagnostic for the full table's small-beta failures: the t > 0 approximation of the theory.
# (M7) at (alpha 1, beta 0.1) and at (alpha 10, beta 1) share the t = 0 optimum
# pi ∝ mu exp(10 e), so both are scored against the same target. At t > 0 the K -> infinity
# optimum of (M7) is beta log(pi_t / mu_t) = log E[exp(alpha e) | a_t], which equals the
# diffused target only at beta = 1; at beta 0.1 it is (1/beta) log E[exp(e) | a_t], smaller
# by a Jensen gap wherever a noisy action's posterior straddles an energy jump.
# If the alpha-10 run's TV is much lower, that gap (not the budget) is the failure.
include: ../full.yaml
name: toy-small-beta-exact-tilt
tasks: [moons, checkerboard, 8gaussians]
seeds: [0]
toy:
  align: {alpha: 10.0}
sweep:
  align.beta: [1.0]
