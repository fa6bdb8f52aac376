# Issue 25: is the critic's shared lean necessary for best-of-4's harm, or only sufficient?
# Picking by the leaned action coordinate alone, with no critic, reproduces best-of-4's halved
# score on hopper-medium (hopper-medium-lean.yaml): sufficient. Here best-of-4 picks by
# Q - w . a, where w . a is the part of Q that is one direction shared by every state, fitted
# offline on the alignment set (pooled within-state least squares, critic_lean.rs). The pick
# keeps the critic's per-state ranking and drops its lean. If the harm was the lean, the score
# returns to the BDM's plain level or above; if it stays at best-of-4's, the lean was not
# necessary. recipe/bdm-steps-rows.yaml's rows (25k-step BDM, the table's 20k critic), where
# best-of-4 by Q scores 24.2 / 9.9 / 11.8 against the BDM's 51.4 / 10.8 / 7.4 plainly.
# 3 seeds x 10 episodes.
include: ../recipe/bdm-steps-rows.yaml
name: locomotion-cpu-diagnostic-remove-lean
locomotion:
  methods: [best-of-n]
  remove_critic_lean: true
sweep:
  best_of: [4]
